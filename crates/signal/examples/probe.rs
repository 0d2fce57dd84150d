use cyclic_signal::{AnalysisConfig, Analyzer};
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let mut rdr = csv::Reader::from_path(&args[1]).unwrap();
    let h: Vec<String> = rdr.headers().unwrap().iter().map(str::to_owned).collect();
    let k = h.iter().position(|n| n == &args[2]).unwrap();
    let (mut t, mut x) = (vec![], vec![]);
    for r in rdr.records() {
        let r = r.unwrap();
        t.push(r[0].parse::<f64>().unwrap());
        x.push(r[k].parse::<f64>().unwrap());
    }
    let a = Analyzer::new(AnalysisConfig::default())
        .unwrap()
        .analyze(&t, &x)
        .unwrap();
    println!("rough {} window {:?}", a.rough_period, a.smoothing);
    println!("stretches {:?}", a.stretches);
    let step = a.t.len() / 60;
    println!(
        "rho {:?}",
        a.periodicity
            .iter()
            .step_by(step)
            .map(|v| (v * 100.0).round() / 100.0)
            .collect::<Vec<_>>()
    );
    println!(
        "peaks {:?}",
        a.peaks
            .iter()
            .map(|p| (p.t * 100.0).round() / 100.0)
            .collect::<Vec<_>>()
    );
    println!(
        "valleys {:?}",
        a.valleys
            .iter()
            .map(|p| (p.t * 100.0).round() / 100.0)
            .collect::<Vec<_>>()
    );
    println!(
        "peak periods {:?}",
        a.peak_periods()
            .iter()
            .map(|p| (p * 1000.0).round() / 1000.0)
            .collect::<Vec<_>>()
    );
}
