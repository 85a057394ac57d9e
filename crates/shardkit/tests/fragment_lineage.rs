//! Fragments carry a depth and a parent id, and a policy decides whether they break
//! again: by depth, by volume and by size, through every method.

use shardkit::{
    builtin, fracture, BreakPolicy, GlassOptions, GlassPattern, Method, PatternOptions,
    PlanarOptions, Sites, Solid, VoronoiOptions, ROOT_ID,
};
use std::collections::HashSet;

fn methods() -> Vec<Method> {
    vec![
        Method::Planar(PlanarOptions {
            pieces: 4,
            seed: 1,
            ..Default::default()
        }),
        Method::Voronoi(VoronoiOptions {
            sites: Sites::Uniform { count: 4 },
            seed: 2,
            ..Default::default()
        }),
        Method::Glass(
            GlassPattern::radial(&PatternOptions {
                rays: 5,
                rings: 1,
                ..Default::default()
            })
            .unwrap(),
            GlassOptions {
                radius: 0.2,
                normal: Some([0.0, 0.0, 1.0]),
                ..Default::default()
            },
        ),
    ]
}

#[test]
fn depth_parent_and_ids_follow_the_breaks() {
    let solid = Solid::new(builtin::builtin("bunny").unwrap()).unwrap();
    for method in methods() {
        let first = fracture(&solid, &method).unwrap();
        assert!(first.len() >= 2);
        let mut ids = HashSet::new();
        for f in &first {
            assert_eq!((f.depth, f.parent), (1, ROOT_ID));
            assert!(ids.insert(f.id) && f.id != ROOT_ID);
        }
        let policy = BreakPolicy::default();
        let parent = &first[0];
        let second = parent
            .fracture(&method, &policy)
            .unwrap()
            .expect("depth 1 may break");
        for f in &second {
            assert_eq!((f.depth, f.parent), (2, parent.id));
            assert!(ids.insert(f.id), "id {} repeats", f.id);
        }
        // The same break gives the same ids.
        let again = parent.fracture(&method, &policy).unwrap().unwrap();
        assert_eq!(again, second);
        // The volumes of the children add up to the parent's.
        let total: f64 = second.iter().map(|f| f.mass.volume).sum();
        assert!((total - parent.mass.volume).abs() <= 1e-5 * parent.mass.volume);
    }
}

#[test]
fn the_policy_stops_breaking_by_depth_volume_and_size() {
    let solid = Solid::new(builtin::builtin("sphere").unwrap()).unwrap();
    let method = &methods()[0];
    let first = fracture(&solid, method).unwrap();
    let f = &first[0];
    let by_depth = BreakPolicy {
        max_depth: 1,
        ..Default::default()
    };
    assert_eq!(f.fracture(method, &by_depth).unwrap(), None);
    let by_volume = BreakPolicy {
        min_volume: f.mass.volume * 1.01,
        ..Default::default()
    };
    assert_eq!(f.fracture(method, &by_volume).unwrap(), None);
    let by_size = BreakPolicy {
        min_size: f.size() * 1.01,
        ..Default::default()
    };
    assert_eq!(f.fracture(method, &by_size).unwrap(), None);
    let loose = BreakPolicy {
        max_depth: 2,
        min_volume: f.mass.volume * 0.99,
        min_size: f.size() * 0.99,
    };
    assert!(loose.allows(f));
    let second = f.fracture(method, &loose).unwrap().unwrap();
    // At depth 2 the same policy says no.
    assert!(second.iter().all(|g| !loose.allows(g)));
}
