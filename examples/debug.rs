use bristlebot::collocation::periodic_orbit;
use bristlebot::groups::Groups;
use bristlebot::BotParams;
fn main() {
    let bot = BotParams::from_ui(25.0, 12.0, 2.0, 8.0, 25.0, 9.81).unwrap();
    for eta in [0.2, 0.25, 0.27, 0.28, 0.29, 0.3] {
        let g = Groups::new(&bot, 9.0, eta);
        let t = std::time::Instant::now();
        match periodic_orbit(&g, None) {
            Ok(o) => println!("{eta} ok n_min {} K {} it {}", o.n_min, o.harmonics, o.iterations),
            Err(e) => println!("{eta} err {e:?}"),
        }
        println!("  {:?}", t.elapsed());
    }
}
