//! Per-period peak force and threshold crossings of a recording's reconstructed soil force.
//!
//! `cargo run --release -p compactor-tools --bin periods -- REC LAYOUT T0 T1`

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let layout = field_io::Layout::from_file(std::path::Path::new(&a[2])).expect("layout");
    let rec = field_io::open(std::path::Path::new(&a[1]), &layout).expect("recording");
    let f = rec
        .forces(&field_io::ForceOptions::default())
        .expect("forces");
    let (t0, t1): (f64, f64) = (a[3].parse().unwrap(), a[4].parse().unwrap());
    let w = f.series.window(t0, t1);
    let (t, fb, ang) = (
        w.time_s(),
        w.values("F_b").unwrap(),
        w.values("angle").unwrap(),
    );
    let t_wrap = (1..t.len())
        .find(|&i| ang[i] < ang[i - 1] - 3.0)
        .map(|i| t[i])
        .unwrap_or(t0);
    let freq = w.values("freq").unwrap()[t.len() / 2];
    for tol in [0.02, 0.05, 0.08, 0.15, 0.3] {
        let c =
            compactor_core::modes::classify_force_signal(t, fb, t_wrap, 1.0 / freq, 15e3, tol, 8);
        println!("rel_tol {tol}: {c:?}");
    }
    let mut k0 = 0;
    for i in 1..t.len() {
        if ang[i] < ang[i - 1] - 3.0 {
            let seg = &fb[k0..i];
            let peak = seg.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let ups = seg
                .windows(2)
                .filter(|p| p[0] <= 15e3 && p[1] > 15e3)
                .count();
            let ipk = seg.iter().position(|&x| x == peak).unwrap_or(0);
            println!(
                "period from {:.4}: peak {:>7.0} N at +{:.2} ms, {} rises through 15 kN",
                t[k0],
                peak,
                1e3 * (t[k0 + ipk] - t[k0]),
                ups
            );
            k0 = i;
        }
    }
}
