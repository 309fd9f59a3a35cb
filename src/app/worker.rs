//! A named background thread with a bounded command channel and a bounded event channel.
//!
//! The UI never blocks on it: commands go through a small outbox that is flushed with
//! `try_send` every frame, events are drained with `try_recv`. A panic inside the thread is
//! caught and reported by [`Worker::failure`]. Dropping the handle disconnects the command
//! channel, which is the thread's signal to stop, and the event channel (a blocked send
//! returns), and joins it.
//!
//! A worker whose work must not slow the annealer (the preview's passes while it yields) can
//! run at the lowest CPU priority: [`lower_this_threads_priority`].

use std::collections::VecDeque;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::mpsc::{sync_channel, Receiver, SyncSender, TrySendError};
use std::thread::JoinHandle;

use anyhow::Context as _;

/// Handle of a running worker thread.
pub struct Worker<C, E> {
    name: String,
    commands: Option<SyncSender<C>>,
    outbox: VecDeque<C>,
    events: Receiver<E>,
    thread: Option<JoinHandle<Result<(), String>>>,
    failure: Option<String>,
}

/// Turns a panic payload into its message.
fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_owned()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".to_owned()
    }
}

/// A one-thread rayon pool named `name` whose thread runs at the lowest CPU priority
/// ([`lower_this_threads_priority`]): where a worker's rayon work goes while it yields to the
/// annealer, preempted whenever the annealer's threads (or the window's) want the core
/// (measured in docs/notes/preview-and-explorer.md). `None` if the thread cannot start (the
/// work then runs on the global pool).
pub fn yielding_pool(name: &'static str) -> Option<rayon::ThreadPool> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .thread_name(move |_| name.into())
        .start_handler(|_| {
            lower_this_threads_priority();
        })
        .build()
        .ok()
}

/// Puts the calling thread at the lowest CPU priority: on Linux the `SCHED_IDLE` policy, under
/// which the thread runs only on cycles that no thread of normal priority wants (and is
/// preempted at once when one wakes), so it takes only what the annealer, the window and
/// other programs leave. There is no way back for an unprivileged thread (the kernel refuses
/// to leave `SCHED_IDLE` without `CAP_SYS_NICE`), so use it on threads made for such work.
/// Returns whether the priority was lowered; elsewhere it does nothing and returns false.
pub fn lower_this_threads_priority() -> bool {
    #[cfg(target_os = "linux")]
    {
        let param = libc::sched_param { sched_priority: 0 };
        // SAFETY: `sched_setscheduler` reads the one `sched_param` passed by reference, which
        // lives across the call; pid 0 names the calling thread (Linux schedules threads).
        #[allow(unsafe_code)]
        let status = unsafe { libc::sched_setscheduler(0, libc::SCHED_IDLE, &param) };
        status == 0
    }
    #[cfg(not(target_os = "linux"))]
    {
        false
    }
}

impl<C: Send + 'static, E: Send + 'static> Worker<C, E> {
    /// Spawns the thread `name`, running `body(commands, events)`. `on_exit` runs on the thread
    /// after `body` returns or panics (e.g. to wake the UI so it notices).
    pub fn spawn(
        name: &str,
        command_capacity: usize,
        event_capacity: usize,
        body: impl FnOnce(Receiver<C>, SyncSender<E>) + Send + 'static,
        on_exit: impl FnOnce() + Send + 'static,
    ) -> anyhow::Result<Self> {
        let (command_tx, command_rx) = sync_channel(command_capacity);
        let (event_tx, event_rx) = sync_channel(event_capacity);
        let thread = std::thread::Builder::new()
            .name(name.to_owned())
            .spawn(move || {
                let result = catch_unwind(AssertUnwindSafe(move || body(command_rx, event_tx)))
                    .map_err(|payload| panic_message(payload.as_ref()));
                on_exit();
                result
            })
            .with_context(|| format!("could not start the {name} thread"))?;
        Ok(Worker {
            name: name.to_owned(),
            commands: Some(command_tx),
            outbox: VecDeque::new(),
            events: event_rx,
            thread: Some(thread),
            failure: None,
        })
    }

    /// Queues a command and sends what the channel takes now; the rest goes on the next flush.
    pub fn send(&mut self, command: C) {
        self.outbox.push_back(command);
        self.flush();
    }

    /// Sends queued commands until the channel is full. Never blocks.
    pub fn flush(&mut self) {
        let Some(tx) = &self.commands else { return };
        while let Some(command) = self.outbox.pop_front() {
            match tx.try_send(command) {
                Ok(()) => {}
                Err(TrySendError::Full(command)) => {
                    self.outbox.push_front(command);
                    return;
                }
                Err(TrySendError::Disconnected(_)) => {
                    self.outbox.clear();
                    return;
                }
            }
        }
    }

    /// The next event, if one is waiting. Never blocks.
    pub fn try_recv(&mut self) -> Option<E> {
        self.events.try_recv().ok()
    }

    /// Waits up to `timeout` for the next event (for tests; the UI uses [`Self::try_recv`]).
    #[cfg(test)]
    pub fn recv_timeout(&mut self, timeout: std::time::Duration) -> Option<E> {
        self.events.recv_timeout(timeout).ok()
    }

    /// Waits for the thread to end and returns why it ended (for tests: the UI polls
    /// [`Self::failure`], which never blocks).
    #[cfg(test)]
    pub fn wait_for_end(&mut self) -> Option<&str> {
        if let Some(thread) = &self.thread {
            while !thread.is_finished() {
                std::thread::yield_now();
            }
        }
        self.failure()
    }

    /// If the thread has ended on its own (a panic, or it returned), why; `None` while it runs.
    pub fn failure(&mut self) -> Option<&str> {
        if self.failure.is_none() && self.thread.as_ref().is_some_and(|t| t.is_finished()) {
            let message = match self.thread.take().map(JoinHandle::join) {
                Some(Ok(Err(panic))) => format!("the {} worker failed: {panic}", self.name),
                Some(Err(_)) => format!("the {} worker failed", self.name),
                Some(Ok(Ok(()))) | None => format!("the {} worker stopped", self.name),
            };
            self.failure = Some(message);
        }
        self.failure.as_deref()
    }
}

impl<C, E> Drop for Worker<C, E> {
    fn drop(&mut self) {
        // Disconnecting the command channel tells the thread to stop; disconnecting the event
        // channel ends a send that waits for room.
        self.commands = None;
        drop(std::mem::replace(&mut self.events, sync_channel(0).1));
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn echoes_then_stops_on_drop() {
        let mut w: Worker<u32, u32> = Worker::spawn(
            "echo",
            2,
            2,
            |rx, tx| {
                while let Ok(v) = rx.recv() {
                    let _ = tx.send(v * 2);
                }
            },
            || {},
        )
        .unwrap();
        w.send(21);
        assert_eq!(w.recv_timeout(Duration::from_secs(10)), Some(42));
        assert!(w.failure().is_none());
        drop(w); // joins: the test would hang here if the thread did not stop
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn a_thread_can_lower_its_own_priority_and_no_other() {
        let policy = || {
            // Field 41 of /proc/thread-self/stat is the scheduling policy (SCHED_IDLE = 5).
            let stat = std::fs::read_to_string("/proc/thread-self/stat").unwrap();
            let after_name = &stat[stat.rfind(')').unwrap() + 2..];
            after_name
                .split_whitespace()
                .nth(38)
                .unwrap()
                .parse::<i32>()
                .unwrap()
        };
        let before = policy();
        let lowered = std::thread::Builder::new()
            .name("lowered".into())
            .spawn(move || (lower_this_threads_priority(), policy()))
            .unwrap()
            .join()
            .unwrap();
        assert_eq!(lowered, (true, libc::SCHED_IDLE));
        assert_eq!(policy(), before, "the calling thread's policy changed too");
    }

    #[test]
    fn a_worker_waiting_to_send_stops_when_dropped() {
        let w: Worker<(), u32> = Worker::spawn(
            "sender",
            1,
            1,
            |_rx, tx| {
                // The second send waits for room: nobody drains the events.
                for v in 0.. {
                    if tx.send(v).is_err() {
                        return;
                    }
                }
            },
            || {},
        )
        .unwrap();
        std::thread::sleep(Duration::from_millis(20));
        drop(w); // joins: the test would hang here if the blocked send did not return
    }

    #[test]
    fn a_panic_is_reported_not_propagated() {
        let mut w: Worker<(), ()> =
            Worker::spawn("doomed", 1, 1, |_rx, _tx| panic!("boom"), || {}).unwrap();
        // The event channel disconnects while the panic unwinds, before the thread has ended,
        // so wait for the end itself rather than for the channel.
        let message = w
            .wait_for_end()
            .expect("the worker's panic was not reported")
            .to_owned();
        assert!(message.contains("boom"), "{message}");
    }
}
