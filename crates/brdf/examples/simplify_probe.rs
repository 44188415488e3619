fn main() {
    for j in std::env::args().skip(1) {
        let d = specula_brdf::MaterialDesc::from_json_str(&j).unwrap();
        let s = specula_brdf::simplify::simplify(&d, std::env::var("TOL").map_or(0.01, |t| t.parse().unwrap()), &Default::default(), 96);
        println!("{j}");
        for x in &s.decisions { println!("  {x:?}"); }
    }
}
