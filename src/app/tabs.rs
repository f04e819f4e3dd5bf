//! The bottom panel's tabs, and their names on the command line (`app --tab`).

/// Which tab of the bottom panel is open.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BottomTab {
    /// Best cost per iteration.
    Convergence,
    /// Tracking over time.
    Tracking,
    /// Metrics table with the paper's figures.
    Metrics,
    /// The robustness study: clearance histogram and P(collision).
    Robustness,
}

impl BottomTab {
    /// Every tab with its command-line name.
    pub const NAMES: [(&'static str, BottomTab); 4] = [
        ("convergence", BottomTab::Convergence),
        ("tracking", BottomTab::Tracking),
        ("metrics", BottomTab::Metrics),
        ("robustness", BottomTab::Robustness),
    ];

    /// The tab called `name` (as in [`Self::NAMES`]), or an error naming the choices.
    pub fn from_name(name: &str) -> Result<Self, String> {
        Self::NAMES
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, t)| *t)
            .ok_or_else(|| {
                let names: Vec<_> = Self::NAMES.iter().map(|(n, _)| *n).collect();
                format!("unknown tab {name:?}; use {}", names.join(", "))
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_tab_is_found_by_its_name_and_unknown_names_list_the_choices() {
        for (name, tab) in BottomTab::NAMES {
            assert_eq!(BottomTab::from_name(name), Ok(tab));
        }
        let err = BottomTab::from_name("Tracking").unwrap_err();
        assert!(
            err.contains("\"Tracking\"") && err.contains("convergence, tracking, metrics, robustness"),
            "{err}"
        );
    }
}
