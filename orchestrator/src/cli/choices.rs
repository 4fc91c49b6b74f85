//! The command line's enumerated choices: one clap `ValueEnum` per library enum that an option
//! selects, mapped one to one onto it (the libraries do not depend on clap). The variants'
//! doc comments are the help lines of their values. The navbench enums (`Tier`, `RobotClass`)
//! derive `ValueEnum` themselves, behind fopid-studies' `clap` feature.
use fopid_cosim::trajectory::TrajectoryFormat;
use fopid_navigation::MapSource;
use fopid_robot::scenario::PlantKind;
use fopid_ssp::Coupling;

/// A command-line enum `$choice` with the variants of the library enum `$library`, converted
/// both ways (the matches are exhaustive: a variant added to the library must be added here).
macro_rules! choice_of {
    ($(#[$doc:meta])* $choice:ident => $library:ident { $($(#[$variant_doc:meta])* $variant:ident,)+ }) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
        pub enum $choice {
            $($(#[$variant_doc])* $variant,)+
        }

        impl From<$choice> for $library {
            fn from(choice: $choice) -> Self {
                match choice {
                    $($choice::$variant => $library::$variant,)+
                }
            }
        }

        impl From<$library> for $choice {
            fn from(value: $library) -> Self {
                match value {
                    $($library::$variant => $choice::$variant,)+
                }
            }
        }
    };
}

choice_of! {
    /// `--plant`: which plant closes the loop ([`PlantKind`]).
    PlantChoice => PlantKind {
        /// The paper's analytic model (eq. 14 + eq. 5).
        Paper,
        /// The rapier2d world (`rapier-world`): the same robot with a no-slip traction solve capped
        /// by friction, obstacles, range sensors and collision events (scenario table `[world]`).
        Rapier,
    }
}

choice_of! {
    /// `--coupling`: how values move between components within a step ([`Coupling`]).
    CouplingChoice => Coupling {
        /// Feedthrough acts within the step (ours).
        GaussSeidel,
        /// Every component steps on the previous step's outputs (libcosim).
        Jacobi,
    }
}

choice_of! {
    /// `--format`: the file format of the recorded trajectory ([`TrajectoryFormat`]).
    TrajectoryFormatChoice => TrajectoryFormat {
        /// `trajectory.csv`: text, one row per recorded step.
        Csv,
        /// `trajectory.arrow`: the Arrow IPC file format (Feather v2), columnar binary.
        Arrow,
    }
}

choice_of! {
    /// `--modes`: where the navigator's map comes from ([`MapSource`]).
    MapSourceChoice => MapSource {
        /// Built online from the range scans (log-odds, unknown cells free): a real robot's case.
        Sensed,
        /// Rasterised from the scenario's world at the start.
        Known,
    }
}
