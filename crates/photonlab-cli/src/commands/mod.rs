//! One module per subcommand: its own clap flags, then validate, call the library, print or
//! write. The dispatch from the parsed subcommand lives in `cli.rs`, above the commands, so
//! no command module depends on the subcommand list (nor on another command).

pub mod code;
pub mod deblur;
pub mod denoise;
pub mod design;
pub mod estimate;
pub mod ir;
pub mod metrics;
pub mod mip_camera;
pub mod nuc;
pub mod nuc_video;
pub mod reverse;
pub mod simulate;
pub mod snapshot;
pub mod snr;
