//! IMU samples as a capture directory carries them (`imu.csv`), simulated or real.
//!
//! `imu.csv` columns: `t_s, ax_m_s2, ay_m_s2, az_m_s2, gx_rad_s, gy_rad_s, gz_rad_s` —
//! specific force and angular rate in the IMU frame (co-located with, and aligned to, the
//! radar frame unless the scene says otherwise).

use std::io::{BufRead, Write};

/// One IMU reading.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ImuSample {
    /// Time (s) on the capture's clock (frame 0's trigger = trigger delay).
    pub t_s: f64,
    /// Specific force (m/s²), IMU frame.
    pub accel_m_s2: [f64; 3],
    /// Angular rate (rad/s), IMU frame.
    pub gyro_rad_s: [f64; 3],
}

/// The header line of `imu.csv`.
pub const IMU_CSV_HEADER: &str = "t_s,ax_m_s2,ay_m_s2,az_m_s2,gx_rad_s,gy_rad_s,gz_rad_s";

/// An `imu.csv` that cannot be read; names the line and column.
#[derive(Debug, thiserror::Error)]
#[error("line {line}: {}{msg}", if field.is_empty() { String::new() } else { format!("{field}: ") })]
pub struct ImuCsvError {
    /// 1-based line.
    pub line: usize,
    /// Column name.
    pub field: String,
    /// What is wrong.
    pub msg: String,
}

/// Write samples as `imu.csv`.
pub fn write_imu_csv<W: Write>(mut w: W, samples: &[ImuSample]) -> std::io::Result<()> {
    writeln!(w, "{IMU_CSV_HEADER}")?;
    for s in samples {
        writeln!(
            w,
            "{},{},{},{},{},{},{}",
            s.t_s,
            s.accel_m_s2[0],
            s.accel_m_s2[1],
            s.accel_m_s2[2],
            s.gyro_rad_s[0],
            s.gyro_rad_s[1],
            s.gyro_rad_s[2]
        )?;
    }
    Ok(())
}

/// Read `imu.csv` (header required; times must increase).
pub fn read_imu_csv<R: BufRead>(r: R) -> Result<Vec<ImuSample>, ImuCsvError> {
    let names: Vec<&str> = IMU_CSV_HEADER.split(',').collect();
    let mut out: Vec<ImuSample> = Vec::new();
    let mut header = false;
    for (i, line) in r.lines().enumerate() {
        let n = i + 1;
        let line = line.map_err(|e| ImuCsvError {
            line: n,
            field: String::new(),
            msg: e.to_string(),
        })?;
        let line = line.trim_end_matches('\r');
        if i == 0 {
            if line.trim() != IMU_CSV_HEADER {
                return Err(ImuCsvError {
                    line: 1,
                    field: "header".into(),
                    msg: format!("expected '{IMU_CSV_HEADER}'"),
                });
            }
            header = true;
            continue;
        }
        if line.trim().is_empty() {
            continue;
        }
        let cols: Vec<&str> = line.split(',').collect();
        if cols.len() != names.len() {
            return Err(ImuCsvError {
                line: n,
                field: String::new(),
                msg: format!("expected {} columns, got {}", names.len(), cols.len()),
            });
        }
        let mut v = [0.0f64; 7];
        for (k, c) in cols.iter().enumerate() {
            v[k] = c
                .trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| ImuCsvError {
                    line: n,
                    field: names[k].into(),
                    msg: format!("expected a finite number, got '{c}'"),
                })?;
        }
        if let Some(prev) = out.last()
            && v[0] <= prev.t_s
        {
            return Err(ImuCsvError {
                line: n,
                field: "t_s".into(),
                msg: format!("time {} does not increase (previous {})", v[0], prev.t_s),
            });
        }
        out.push(ImuSample {
            t_s: v[0],
            accel_m_s2: [v[1], v[2], v[3]],
            gyro_rad_s: [v[4], v[5], v[6]],
        });
    }
    if !header {
        return Err(ImuCsvError {
            line: 1,
            field: "header".into(),
            msg: format!("empty file: expected '{IMU_CSV_HEADER}'"),
        });
    }
    Ok(out)
}
