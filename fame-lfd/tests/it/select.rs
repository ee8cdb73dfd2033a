//! Distance matrices and diversity selection.

use crate::descriptors;
use fame_lfd::{distance_matrix, farthest_point_selection, kmeans_selection};

#[test]
fn selection_is_deterministic_and_diverse() {
    let [chair, chair2, table] = descriptors().clone();
    let set = vec![chair.clone(), chair2.clone(), table.clone(), chair.clone()];
    let m = distance_matrix(&set);
    for i in 0..4 {
        assert_eq!(m.get(i, i), 0);
        for j in 0..4 {
            assert_eq!(m.get(i, j), m.get(j, i));
            assert_eq!(m.get(i, j), set[i].distance(&set[j]));
        }
    }
    let a = farthest_point_selection(&m, 0.5, 3).expect("fraction");
    assert_eq!(a, farthest_point_selection(&m, 0.5, 3).expect("fraction"));
    assert_eq!(a.len(), 2);
    // The two duplicates of the chair are never both kept.
    assert!(!(a.contains(&0) && a.contains(&3)));
    assert!(farthest_point_selection(&m, 0.0, 3).is_err());
    let k = kmeans_selection(&m, 2, 1, 5).expect("clusters");
    assert_eq!(k, kmeans_selection(&m, 2, 1, 5).expect("clusters"));
    assert!(!k.is_empty() && k.len() <= 2);
}
