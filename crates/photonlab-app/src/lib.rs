//! # photonlab-app
//!
//! The work photonlab's front ends (the `photonlab` CLI and the Python package) both run, so
//! that each only maps its flags or keyword arguments onto one library call: folders of files
//! ([`folder`]), the per-file corrections and FLIR-to-temperature conversions of a folder
//! ([`per_file`]), the NUC-then-temperature chain of thermal frames ([`thermal`]) and the
//! reader → corrector → writer pipeline of a video ([`video_stream`]), and the output rules
//! every one of them writes by ([`output`]).
//!
//! It never prints and never exits; errors are [`photonlab_nuc::NucError`]s (or
//! [`photonlab_core::CoreError`]s for folder planning), naming the parameter at fault.
#![deny(missing_docs)]

pub mod folder;
pub mod output;
pub mod per_file;
pub mod thermal;
pub mod video_stream;
