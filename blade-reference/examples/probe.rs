//! The reference's first frequencies for meshes of several orders and sizes (convergence at a glance).
use blade_reference::*;
fn main() {
    for (elements, order, stiff) in [(12, 3, 1e7), (24, 3, 1e7), (12, 3, 1e9), (12, 2, 1e7), (24, 2, 1e7), (48, 1, 1e7), (96, 1, 1e7)] {
        let b = Blade { length: 1.0, hub_radius: 0.0, precone: 0.0, rotor_speed: 0.0, stations: vec![Station::plain(0.0, 1.0, 1.0, 4.0, 0.25), Station::plain(1.0, 1.0, 1.0, 4.0, 0.25)], kinks: vec![], hinges: vec![], stiff };
        let a = analyse(&b, Mesh { elements, order }).unwrap();
        println!("{elements} {order} {stiff:e}: {:?}", &a.frequencies[..4]);
    }
}
