//! The rerun SDK surface this crate logs through, under one name (`crate::rr`).
//!
//! The `rerun` umbrella crate's "sdk" feature is a set of re-exports of `re_sdk`,
//! `re_sdk_types` and `re_chunk`, but enabling it also compiles the viewer-side crates (data
//! platform client, OAuth with TLS, the entity database). Depending on the three crates directly
//! and re-exporting what we use keeps `.rrd` writing identical at a fraction of the build.

pub(crate) use re_chunk::TimeColumn;
pub(crate) use re_sdk::*;
pub(crate) use re_sdk_types::archetypes::*;
pub(crate) use re_sdk_types::components::TextLogLevel;
pub(crate) use re_sdk_types::{components, datatypes};
