//! Shared helpers of the integration tests: a deterministic noise source and
//! CSV loading.

#![allow(dead_code, unreachable_pub)]

use std::path::PathBuf;

/// Deterministic standard normal samples (xorshift64* and Box-Muller).
pub struct Noise(u64);

impl Noise {
    pub fn new(seed: u64) -> Self {
        Self(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }

    pub fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let r = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D);
        ((r >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    pub fn normal(&mut self) -> f64 {
        let (u1, u2) = (self.uniform(), self.uniform());
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
}

pub fn fixture(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(rel)
}

/// Columns of a CSV file with a header, by name.
pub struct Table {
    pub names: Vec<String>,
    pub columns: Vec<Vec<f64>>,
}

impl Table {
    pub fn read(rel: &str) -> Self {
        let mut rdr = csv::Reader::from_path(fixture(rel)).expect("fixture readable");
        let names: Vec<String> = rdr
            .headers()
            .expect("fixture readable")
            .iter()
            .map(str::to_owned)
            .collect();
        let mut columns = vec![Vec::new(); names.len()];
        for rec in rdr.records() {
            let rec = rec.expect("fixture readable");
            for (c, field) in columns.iter_mut().zip(rec.iter()) {
                c.push(field.trim().parse::<f64>().unwrap_or(f64::NAN));
            }
        }
        Self { names, columns }
    }

    pub fn col(&self, name: &str) -> &[f64] {
        let k = self
            .names
            .iter()
            .position(|n| n == name)
            .expect("fixture readable");
        &self.columns[k]
    }

    /// Raw string column (for non-numeric fields).
    pub fn strings(rel: &str, name: &str) -> Vec<String> {
        let mut rdr = csv::Reader::from_path(fixture(rel)).expect("fixture readable");
        let k = rdr
            .headers()
            .expect("fixture readable")
            .iter()
            .position(|n| n == name)
            .expect("fixture readable");
        rdr.records()
            .map(|r| r.expect("fixture readable")[k].to_owned())
            .collect()
    }
}

pub fn median(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let m = s.len() / 2;
    if s.len() % 2 == 1 {
        s[m]
    } else {
        0.5 * (s[m - 1] + s[m])
    }
}

pub fn uniform_time(n: usize, dt: f64) -> Vec<f64> {
    (0..n).map(|i| i as f64 * dt).collect()
}
