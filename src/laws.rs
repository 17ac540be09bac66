//! The registry of control laws: the names a scenario can select in `options.controller`,
//! one line per law. Each line names the law's type as the `controller` module sees it
//! (`exact::Exact` is `controller::exact::Exact`); the `controller` module dispatches on
//! [`Controller`] through the `with_law!` macro this registry generates, so this file
//! depends on nothing and the `system` holding the choice does not depend on the laws.
//!
//! To add a law: a file in `src/controller/` with a type implementing
//! `controller::Law`, and one line below.

macro_rules! registry {
    ($d:tt $($variant:ident = $name:literal => $law:path),* $(,)?) => {
        /// The control laws a scenario can select (`options.controller`).
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub enum Controller {
            $(#[doc = concat!("`", $name, "`")] $variant),*
        }

        impl Controller {
            /// Every registered law, in registration order.
            pub const ALL: &'static [Controller] = &[$(Controller::$variant),*];
            /// The name in scenario files.
            pub fn name(self) -> &'static str {
                match self { $(Controller::$variant => $name),* }
            }
        }

        /// Evaluates `$body` with the type alias `$L` bound to the law selected by `$c`;
        /// used inside the `controller` module, where the laws' paths resolve.
        macro_rules! with_law {
            ($d c:expr, $d L:ident => $d body:expr) => {
                match $d c { $($crate::laws::Controller::$variant => { type $d L = $law; $d body }),* }
            };
        }
        pub(crate) use with_law;
    };
}

registry! { $
    Exact = "exact" => exact::Exact,
    ExactSeeded = "exact-seeded" => exact::ExactSeeded,
    Paper = "paper" => paper::Paper,
    MutantAlpha2 = "mutant-alpha2" => mutants::MutantAlpha2,
    MutantBGammaTau = "mutant-b-gamma-tau" => mutants::MutantBGammaTau,
    MutantTauSign = "mutant-tau-sign" => mutants::MutantTauSign,
    MutantGammaInverse = "mutant-gamma-inverse" => mutants::MutantGammaInverse,
    MutantOwnAgent = "mutant-own-agent" => mutants::MutantOwnAgent,
}

impl Controller {
    /// The law of a scenario name.
    pub fn from_name(name: &str) -> Option<Controller> {
        Controller::ALL.iter().copied().find(|c| c.name() == name)
    }
    /// The registered names, for messages.
    pub fn names() -> Vec<&'static str> {
        Controller::ALL.iter().map(|c| c.name()).collect()
    }
}
