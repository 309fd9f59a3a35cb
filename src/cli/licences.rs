//! `bluenoise --licences`: the crate's licences and the notices of the third-party works the
//! binary contains (THIRD-PARTY.md), each followed by the licence text it names, all compiled
//! into the binary so that a binary user sees them.

/// The notice and the licence texts, in the order printed: (title, text).
pub const TEXTS: [(&str, &str); 8] = [
    ("THIRD-PARTY.md", include_str!("../../THIRD-PARTY.md")),
    ("LICENSE-MIT (bluenoise)", include_str!("../../LICENSE-MIT")),
    (
        "LICENSE-APACHE (bluenoise; also the licence of openqmc-rs and OpenQMC)",
        include_str!("../../LICENSE-APACHE"),
    ),
    (
        "blue-noise-sampler: the MIT licence",
        include_str!("../../assets/licences/blue-noise-sampler-MIT.txt"),
    ),
    (
        "Ubuntu Light (the report's font and egui's): the Ubuntu Font Licence 1.0",
        include_str!("../../assets/fonts/Ubuntu-Light.LICENSE.txt"),
    ),
    (
        "Hack (egui's monospace font)",
        include_str!("../../assets/licences/Hack.txt"),
    ),
    (
        "Noto Emoji (egui's emoji font): the SIL Open Font License 1.1",
        include_str!("../../assets/licences/NotoEmoji-OFL.txt"),
    ),
    (
        "emoji-icon-font and egui-icons (egui's icon fonts): the MIT licence",
        include_str!("../../assets/licences/emoji-icon-font-MIT.txt"),
    ),
];

/// Everything `--licences` prints: each text under a ruled title.
pub fn text() -> String {
    let mut out = String::new();
    for (title, body) in TEXTS {
        let rule = "=".repeat(title.chars().count());
        out.push_str(&format!(
            "{rule}\n{title}\n{rule}\n\n{}\n\n",
            body.trim_end()
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every work the notice names has its licence text in the output.
    #[test]
    fn the_notice_names_what_the_texts_hold() {
        let all = text();
        for needle in [
            "blue-noise-sampler",
            "openqmc-rs",
            "Apache License",
            "Version 2.0, January 2004",
            "Permission is hereby granted",
            "UBUNTU FONT LICENCE",
            "SIL OPEN FONT LICENSE",
            "Source Foundry",
            "John Slegers",
        ] {
            assert!(all.contains(needle), "{needle} missing");
        }
    }
}
