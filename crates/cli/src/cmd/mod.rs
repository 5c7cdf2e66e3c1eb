//! One module per subcommand; each has `Args` (clap) and `run(&Args)`.

pub mod bode;
pub mod budget;
pub mod c2d;
pub mod chirp;
pub mod faults;
pub mod identify;
pub mod limits;
pub mod region;
pub mod replay;
pub mod reproduce;
pub mod run;
pub mod simulate;
pub mod sweep;
pub mod zwidth;
