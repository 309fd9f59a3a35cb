//! The status bar's messages, each belonging to the action it reports on. A new outcome of an
//! action (an import, an export, the preview) replaces what that action said before, so a
//! message never outlives what it describes; other errors (a worker that failed, a run that
//! could not start) stay until dismissed.

/// The action a message reports on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Topic {
    /// Importing a mask (typed path, dropped file or dialog).
    Import,
    /// Exporting the selected mask.
    Export,
    /// The preview's reference and accumulations.
    Preview,
    /// The preview's Frames mode (settings it refuses).
    Frames,
    /// The run's settings (values a Start or Restart refuses).
    Run,
    /// Anything else: failed workers, runs that could not start. These accumulate.
    Other,
}

/// One message.
#[derive(Clone, Debug, PartialEq)]
pub struct Message {
    /// What it reports on.
    pub topic: Topic,
    /// The words shown.
    pub text: String,
    /// An error (red, dismissible) rather than a notice.
    pub is_error: bool,
}

/// Every message shown, oldest first.
#[derive(Debug, Default)]
pub struct Messages {
    shown: Vec<Message>,
}

impl Messages {
    /// Records what `topic` says now: for an action, it replaces the action's earlier message;
    /// under [`Topic::Other`] it is added (once).
    pub fn say(&mut self, topic: Topic, text: String, is_error: bool) {
        let message = Message {
            topic,
            text,
            is_error,
        };
        if topic == Topic::Other {
            if self.shown.contains(&message) {
                return;
            }
        } else {
            self.clear(topic);
        }
        self.shown.push(message);
    }

    /// Forgets what `topic` said.
    pub fn clear(&mut self, topic: Topic) {
        self.shown.retain(|m| m.topic != topic);
    }

    /// Forgets the notices of `topic` (its errors stay until dismissed or replaced).
    pub fn clear_notices(&mut self, topic: Topic) {
        self.shown.retain(|m| m.topic != topic || m.is_error);
    }

    /// The errors, oldest first.
    pub fn errors(&self) -> Vec<String> {
        self.shown
            .iter()
            .filter(|m| m.is_error)
            .map(|m| m.text.clone())
            .collect()
    }

    /// The notices, oldest first.
    pub fn notices(&self) -> Vec<String> {
        self.shown
            .iter()
            .filter(|m| !m.is_error)
            .map(|m| m.text.clone())
            .collect()
    }

    /// Removes the `i`-th error (as [`Self::errors`] lists them).
    pub fn dismiss_error(&mut self, i: usize) {
        if let Some(at) = self
            .shown
            .iter()
            .enumerate()
            .filter(|(_, m)| m.is_error)
            .nth(i)
            .map(|(at, _)| at)
        {
            self.shown.remove(at);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_actions_outcome_replaces_what_it_said_and_others_accumulate() {
        let mut m = Messages::default();
        m.say(Topic::Import, "no file dialog".into(), true);
        m.say(Topic::Export, "wrote a.npy".into(), false);
        m.say(Topic::Import, "imported b.npy".into(), false);
        assert_eq!(m.errors(), Vec::<String>::new());
        assert_eq!(m.notices(), vec!["wrote a.npy", "imported b.npy"]);
        m.say(Topic::Import, "could not import c".into(), true);
        assert_eq!(m.notices(), vec!["wrote a.npy"]);
        assert_eq!(m.errors(), vec!["could not import c"]);
        m.say(Topic::Other, "worker failed".into(), true);
        m.say(Topic::Other, "worker failed".into(), true);
        m.say(Topic::Other, "another".into(), true);
        assert_eq!(
            m.errors(),
            vec!["could not import c", "worker failed", "another"]
        );
        m.dismiss_error(1);
        assert_eq!(m.errors(), vec!["could not import c", "another"]);
        m.say(Topic::Export, "could not export".into(), true);
        m.clear_notices(Topic::Export);
        assert_eq!(m.notices(), Vec::<String>::new());
        m.clear(Topic::Import);
        assert_eq!(m.errors(), vec!["another", "could not export"]);
    }
}
