use ocrtol::sim::{ModelSettings, Simulator, Solver};
fn main() {
    let mut s = ModelSettings::default();
    let solver = std::env::args().nth(1).unwrap_or("modal".into());
    if solver == "banded" {
        s.run.solver = Solver::Banded;
    }
    if let Some(c) = std::env::args().nth(2) {
        s.run.modal_cutoff_hz = c.parse().unwrap();
    }
    if std::env::var("FTZ").is_ok() {
        #[allow(deprecated)]
        unsafe {
            std::arch::x86_64::_mm_setcsr(std::arch::x86_64::_mm_getcsr() | 0x8040);
        }
    }
    let t0 = std::time::Instant::now();
    let sim = Simulator::new(&s).unwrap();
    let t1 = t0.elapsed();
    let off = vec![0.0; sim.supports()];
    let t2 = std::time::Instant::now();
    let tr = sim.simulate_offsets(&off);
    let t3 = t2.elapsed();
    let ind = ocrtol::sim::indicators::compute(&tr.force, sim.window_steps.clone(), &sim.filter);
    println!(
        "modes {:?} build {:?} run {:?} steps {}",
        sim.modes(),
        t1,
        t3,
        sim.steps
    );
    println!("{:?}", ind);
    println!(
        "F0 {} F[100] {} F[1000] {}",
        tr.force[0], tr.force[100], tr.force[1000]
    );
}
#[allow(dead_code)]
fn unused() {}
