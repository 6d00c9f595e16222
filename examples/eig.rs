use ocrtol::model::*;
fn main() {
    let s = ocrtol::sim::ModelSettings::default();
    let sec = Section::new(&s.section).unwrap();
    let rail = RailModel::new(&sec, &s.rail, &s.flange, &s.damping).unwrap();
    let t = std::time::Instant::now();
    for _ in 0..100 { std::hint::black_box(rail.k.inertia_shifted(&rail.m, 1e5)); }
    println!("inertia {:?}", t.elapsed() / 100);
    let t = std::time::Instant::now();
    let b = modal::modal_basis(&rail.k, &rail.m, 100.0, 10000).unwrap();
    println!("basis {} modes {:?}", b.modes, t.elapsed());
}
