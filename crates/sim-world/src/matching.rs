//! One-to-one matching of estimated landmarks to true ones, for map errors that count each
//! true landmark once.

/// Squared distance.
pub(crate) fn dist2(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)
}

/// Minimum-total-distance one-to-one matching of `rows` to `cols` (Hungarian algorithm,
/// O(n²m)); rows beyond the number of columns stay unmatched.
pub(crate) fn hungarian(rows: &[[f64; 2]], cols: &[[f64; 2]]) -> Vec<Option<usize>> {
    // Work with the smaller side as rows of the square-ish problem.
    let transpose = rows.len() > cols.len();
    let (a, b) = if transpose {
        (cols, rows)
    } else {
        (rows, cols)
    };
    let (n, m) = (a.len(), b.len());
    let cost = |i: usize, j: usize| dist2(a[i], b[j]).sqrt();
    let (mut u, mut v) = (vec![0.0; n + 1], vec![0.0; m + 1]);
    let (mut p, mut way) = (vec![0usize; m + 1], vec![0usize; m + 1]);
    for i in 1..=n {
        p[0] = i;
        let mut j0 = 0;
        let mut minv = vec![f64::INFINITY; m + 1];
        let mut used = vec![false; m + 1];
        loop {
            used[j0] = true;
            let (i0, mut delta, mut j1) = (p[j0], f64::INFINITY, 0);
            for j in 1..=m {
                if !used[j] {
                    let cur = cost(i0 - 1, j - 1) - u[i0] - v[j];
                    if cur < minv[j] {
                        minv[j] = cur;
                        way[j] = j0;
                    }
                    if minv[j] < delta {
                        delta = minv[j];
                        j1 = j;
                    }
                }
            }
            for j in 0..=m {
                if used[j] {
                    u[p[j]] += delta;
                    v[j] -= delta;
                } else {
                    minv[j] -= delta;
                }
            }
            j0 = j1;
            if p[j0] == 0 {
                break;
            }
        }
        loop {
            let j1 = way[j0];
            p[j0] = p[j1];
            j0 = j1;
            if j0 == 0 {
                break;
            }
        }
    }
    let mut of_a = vec![None; n];
    for j in 1..=m {
        if p[j] != 0 {
            of_a[p[j] - 1] = Some(j - 1);
        }
    }
    if !transpose {
        return of_a;
    }
    let mut of_rows = vec![None; rows.len()];
    for (i, j) in of_a.iter().enumerate() {
        if let Some(j) = j {
            of_rows[*j] = Some(i);
        }
    }
    of_rows
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The smallest total distance over every one-to-one matching, by brute force.
    fn brute_force(rows: &[[f64; 2]], cols: &[[f64; 2]]) -> f64 {
        fn best(rows: &[[f64; 2]], cols: &[[f64; 2]], used: &mut Vec<bool>) -> f64 {
            let Some((first, rest)) = rows.split_first() else {
                return 0.0;
            };
            let mut min = if rows.len() > used.iter().filter(|u| !**u).count() {
                best(rest, cols, used) // this row unmatched, when rows outnumber free columns
            } else {
                f64::INFINITY
            };
            for j in 0..cols.len() {
                if !used[j] {
                    used[j] = true;
                    min = min.min(dist2(*first, cols[j]).sqrt() + best(rest, cols, used));
                    used[j] = false;
                }
            }
            min
        }
        best(rows, cols, &mut vec![false; cols.len()])
    }

    fn total(rows: &[[f64; 2]], cols: &[[f64; 2]], m: &[Option<usize>]) -> f64 {
        m.iter()
            .enumerate()
            .filter_map(|(i, j)| j.map(|j| dist2(rows[i], cols[j]).sqrt()))
            .sum()
    }

    #[test]
    fn greedy_nearest_is_not_optimal_but_the_matching_is() {
        // Row 0 is nearest to column 0, but taking it forces row 1 far away.
        let rows = [[0.0, 0.0], [1.0, 0.0]];
        let cols = [[0.6, 0.0], [-2.0, 0.0]];
        let m = hungarian(&rows, &cols);
        assert_eq!(m, vec![Some(1), Some(0)]);
        assert!((total(&rows, &cols, &m) - brute_force(&rows, &cols)).abs() < 1e-12);
    }

    #[test]
    fn extra_rows_stay_unmatched_and_every_column_is_used_once() {
        let rows = [[0.0, 0.0], [10.0, 0.0], [0.1, 0.0], [20.0, 0.0]];
        let cols = [[0.0, 0.05], [19.0, 0.0]];
        let m = hungarian(&rows, &cols);
        assert_eq!(m.iter().flatten().count(), 2);
        assert_eq!(m[0], Some(0));
        assert_eq!(m[3], Some(1));
        assert!((total(&rows, &cols, &m) - brute_force(&rows, &cols)).abs() < 1e-12);
    }

    #[test]
    fn empty_sides_match_nothing() {
        assert_eq!(hungarian(&[], &[[1.0, 2.0]]), Vec::<Option<usize>>::new());
        assert_eq!(hungarian(&[[1.0, 2.0]], &[]), vec![None]);
    }

    #[test]
    fn optimal_on_seeded_random_sets() {
        let mut noise = crate::rng::Noise::new(11);
        for n in 1..=6 {
            for m in 1..=6 {
                let mut point = || [5.0 * noise.normal(), 5.0 * noise.normal()];
                let rows: Vec<[f64; 2]> = (0..n).map(|_| point()).collect();
                let cols: Vec<[f64; 2]> = (0..m).map(|_| point()).collect();
                let matching = hungarian(&rows, &cols);
                assert_eq!(matching.iter().flatten().count(), n.min(m));
                let got = total(&rows, &cols, &matching);
                let want = brute_force(&rows, &cols);
                assert!((got - want).abs() < 1e-9, "{n}×{m}: {got} against {want}");
            }
        }
    }
}
