use bristlebot::asymptotic::w_star;
use bristlebot::collocation::periodic_orbit;
use bristlebot::groups::Groups;
use bristlebot::loaded::w_star_loaded;
use bristlebot::BotParams;
fn main() {
    for f in [2.0, 8.0, 25.0, 50.0] {
        let mut g = Groups::new(&BotParams::default(), f, 0.0);
        let wsl = w_star_loaded(&g).unwrap();
        let full = periodic_orbit(&g.with_eta(0.02), None).unwrap().mean_w / 4e-4;
        println!("{f}: w* {} wsl {} full(0.02) {}", w_star(&g), wsl, full);
        g.epsilon = 1e-7;
        let ws = w_star(&g);
        for eta in [4e-2, 2e-2, 1e-2, 5e-3, 2.5e-3] {
            let o = periodic_orbit(&g.with_eta(eta), None).unwrap();
            println!(
                "   eta {eta} dev {:.4e} K {}",
                o.mean_w / eta / eta / ws - 1.0,
                o.harmonics
            );
        }
    }
}
