//! Benchmark suites, runs, metrics, reports and plots for ego-speed estimators.

pub mod bootstrap;
pub mod capture;
pub mod cleanup;
pub mod compare;
mod estimand;
pub mod external;
mod findings;
pub mod junit;
pub mod limits;
mod metrics;
pub mod output;
mod plots;
mod prose;
pub mod record;
mod report;
pub mod results;
pub mod run;
pub mod session;
pub mod staging;
pub mod stress;
pub mod stress_plot;
pub mod suite;
pub mod sweep;
mod trends;
pub mod truth_csv;
pub mod verdict;
