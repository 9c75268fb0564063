//! The CLI's integration tests: one binary, one module per area under `tests/cli/`, all
//! running the real `photonlab` executable. Add a module with
//! `#[path = "cli/<area>.rs"] mod <area>;`.

#[path = "cli/arguments.rs"]
mod arguments;
#[path = "cli/cli_support.rs"]
mod cli_support;
#[path = "cli/corpus.rs"]
mod corpus;
#[path = "cli/csq.rs"]
mod csq;
#[path = "cli/demo.rs"]
mod demo;
#[path = "cli/design.rs"]
mod design;
#[path = "cli/documented_numbers.rs"]
mod documented_numbers;
#[path = "cli/estimate.rs"]
mod estimate;
#[path = "cli/flir_errors.rs"]
mod flir_errors;
#[path = "cli/flutter.rs"]
mod flutter;
#[path = "cli/hostile.rs"]
mod hostile;
#[path = "cli/ir.rs"]
mod ir;
#[path = "cli/nuc.rs"]
mod nuc;
#[path = "cli/outputs.rs"]
mod outputs;
#[path = "cli/simulate.rs"]
mod simulate;
#[path = "cli/strategies.rs"]
mod strategies;
#[path = "cli/video.rs"]
mod video;
