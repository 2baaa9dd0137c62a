//! Benchmark suites, runs, metrics, reports and plots for ego-speed estimators.

pub mod bootstrap;
pub mod capture;
pub mod cleanup;
pub mod compare;
pub mod estimand;
pub mod external;
pub mod findings;
pub mod junit;
pub mod limits;
pub mod metrics;
pub mod output;
pub mod plots;
pub mod prose;
pub mod record;
pub mod report;
pub mod results;
pub mod run;
pub mod session;
pub mod staging;
pub mod stress;
pub mod stress_plot;
pub mod suite;
pub mod sweep;
pub mod trends;
pub mod truth_csv;
pub mod verdict;
