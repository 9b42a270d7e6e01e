//! The Voronoi diagram of the sites as its dual graph: spade's Delaunay triangulation gives each
//! site its Voronoi neighbours (the sites whose cells share an edge with its cell), and the
//! nearest site of any point is found by walking that graph downhill.
//!
//! Nearest means smallest squared distance `(x − sx)² + (y − sy)²` in f64, ties going to the
//! lowest site index; sites at one position are twins, the lowest index owning their cell and the
//! others an empty one. The walk is exact for this rule: a site that is not nearest always has a
//! Delaunay neighbour nearer to the point (Delaunay graphs are greedy-routable), and sites tied
//! at the minimum distance lie on one empty circle whose consecutive sites are Delaunay edges,
//! so the tied set is reached by a search over equal distances.
//!
//! References: F. Aurenhammer, "Voronoi diagrams — a survey of a fundamental geometric data
//! structure", ACM Computing Surveys 23(3), 1991, Sec. 1 (duality with the Delaunay
//! triangulation); P. Bose, P. Morin, "Online routing in triangulations", SIAM J. Comput.
//! 33(4), 2004 (greedy routing on Delaunay graphs); spade 2 documentation
//! (`Triangulation::insert`, `VertexHandle::out_edges`).

use spade::{DelaunayTriangulation, HasPosition, Point2, Triangulation};

/// A triangulation vertex: a site's position and the index of the site owning it.
#[derive(Debug, Clone, Copy)]
struct SiteVertex {
    position: Point2<f64>,
    site: usize,
}

impl HasPosition for SiteVertex {
    type Scalar = f64;

    fn position(&self) -> Point2<f64> {
        self.position
    }
}

/// The `site` of the three far vertices that enclose every site.
const SENTINEL: usize = usize::MAX;

/// Three vertices of a triangle around every site, about 2^31 L from the origin with L the
/// largest |coordinate| of a site (at least 1): every query point (a pixel centre, a site;
/// within 2^29 L of the origin) is nearer to some site than to them, so no walk ever goes
/// there, and they lie outside the empty circle of every Voronoi edge that comes that near,
/// so the neighbours seen from the image are all kept.
fn sentinels(sites: &[[f64; 2]]) -> [SiteVertex; 3] {
    let l = sites
        .iter()
        .fold(1.0f64, |m, s| m.max(s[0].abs()).max(s[1].abs()));
    let r = l * (1u64 << 31) as f64;
    [[-r, -r], [r, -r], [0.0, r]].map(|[x, y]| SiteVertex {
        position: Point2::new(x, y),
        site: SENTINEL,
    })
}

/// The sites and their Voronoi neighbours.
#[derive(Debug, Clone)]
pub struct Diagram {
    sites: Vec<[f64; 2]>,
    /// `owner[i]`: the lowest index at site i's position (i itself unless i has an earlier twin).
    owner: Vec<usize>,
    /// `neighbours[i]`: the owners of the cells adjacent to owner i's cell (empty for twins).
    neighbours: Vec<Vec<usize>>,
}

/// Squared distance from `p` to `s`.
#[inline]
pub fn distance2(p: [f64; 2], s: [f64; 2]) -> f64 {
    let (dx, dy) = (p[0] - s[0], p[1] - s[1]);
    dx * dx + dy * dy
}

impl Diagram {
    /// Builds the diagram of `sites` (`(x, y)` in pixels). Errors: no sites, a coordinate that
    /// is not finite (naming the first such site), or one that spade cannot represent
    /// (|v| > 2^201 or 0 < |v| < 2^−142).
    pub fn new(sites: &[[f64; 2]]) -> Result<Self, String> {
        if sites.is_empty() {
            return Err("no sites: at least one (x, y) point is needed".into());
        }
        if let Some((i, s)) = sites
            .iter()
            .enumerate()
            .find(|(_, s)| !(s[0].is_finite() && s[1].is_finite()))
        {
            return Err(format!("site {i} is ({}, {}): not finite", s[0], s[1]));
        }
        // Twins: in (x, y) order, equal positions are consecutive; the first (lowest index, as
        // the sort is stable) owns them.
        let mut order: Vec<usize> = (0..sites.len()).collect();
        order.sort_by(|&a, &b| {
            let (p, q) = (sites[a], sites[b]);
            p[0].total_cmp(&q[0]).then(p[1].total_cmp(&q[1]))
        });
        let mut owner: Vec<usize> = (0..sites.len()).collect();
        let mut unique: Vec<SiteVertex> = Vec::with_capacity(sites.len());
        for (k, &i) in order.iter().enumerate() {
            match k.checked_sub(1).map(|p| owner[order[p]]) {
                Some(o) if sites[o] == sites[i] => owner[i] = o,
                _ => unique.push(SiteVertex {
                    position: Point2::new(sites[i][0], sites[i][1]),
                    site: i,
                }),
            }
        }
        let refused = |e: spade::InsertionError| {
            format!("the triangulation refuses a site ({e:?}): coordinates must be 0 or between 2^-142 and 2^201 in magnitude")
        };
        // Three far sentinels first, then the sites in (x, y) order (each insertion's walk
        // starts at the previous site): never a degenerate, all-collinear triangulation, whose
        // insertions spade makes in linear time each (20,000 collinear sites took minutes).
        let mut triangulation: DelaunayTriangulation<SiteVertex> = DelaunayTriangulation::new();
        for v in sentinels(sites) {
            triangulation.insert(v).map_err(refused)?;
        }
        for v in unique {
            triangulation.insert(v).map_err(refused)?;
        }
        let mut neighbours = vec![Vec::new(); sites.len()];
        for v in triangulation.vertices() {
            if v.data().site != SENTINEL {
                neighbours[v.data().site] = v
                    .out_edges()
                    .map(|e| e.to().data().site)
                    .filter(|&j| j != SENTINEL)
                    .collect();
            }
        }
        Ok(Self {
            sites: sites.to_vec(),
            owner,
            neighbours,
        })
    }

    /// The sites, as given.
    pub fn sites(&self) -> &[[f64; 2]] {
        &self.sites
    }

    /// The Voronoi neighbours of site `i` (sites whose cells share an edge with its cell); empty
    /// for a twin that owns no cell.
    pub fn neighbours(&self, i: usize) -> &[usize] {
        &self.neighbours[i]
    }

    /// The site owning the cell that holds site `i`: `i`, or the lowest index at its position.
    pub fn owner(&self, i: usize) -> usize {
        self.owner[i]
    }

    /// The nearest site to `p` (lowest index on ties), walking from site `start` (any site;
    /// one near `p` makes the walk short).
    pub fn nearest(&self, p: [f64; 2], start: usize) -> usize {
        let mut current = self.owner[start];
        let mut d = distance2(p, self.sites[current]);
        loop {
            let (mut best, mut best_d, mut tied) = (current, d, false);
            for &j in &self.neighbours[current] {
                let dj = distance2(p, self.sites[j]);
                if dj < best_d || (dj == best_d && j < best) {
                    best = j;
                    best_d = dj;
                }
                tied |= dj == d;
            }
            if best == current {
                return if tied {
                    self.lowest_tied(p, current, d)
                } else {
                    current
                };
            }
            current = best;
            d = best_d;
        }
    }

    /// The lowest index among the sites at squared distance exactly `d` from `p` that are
    /// connected to `from` through such sites.
    fn lowest_tied(&self, p: [f64; 2], from: usize, d: f64) -> usize {
        let mut seen = vec![from];
        let mut stack = vec![from];
        let mut lowest = from;
        while let Some(i) = stack.pop() {
            for &j in &self.neighbours[i] {
                if !seen.contains(&j) && distance2(p, self.sites[j]) == d {
                    seen.push(j);
                    stack.push(j);
                    lowest = lowest.min(j);
                }
            }
        }
        lowest
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn neighbours_of_a_square_and_its_centre() {
        // The centre (1, 1) of the square (0,0), (2,0), (2,2), (0,2) is adjacent to all four
        // corners; each corner to the centre and its two side neighbours.
        let d =
            Diagram::new(&[[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0], [1.0, 1.0]]).unwrap();
        let mut n4 = d.neighbours(4).to_vec();
        n4.sort_unstable();
        assert_eq!(n4, vec![0, 1, 2, 3]);
        let mut n0 = d.neighbours(0).to_vec();
        n0.sort_unstable();
        assert_eq!(n0, vec![1, 3, 4]);
    }

    #[test]
    fn nearest_breaks_ties_by_lowest_index_even_across_the_diagonal() {
        // Four cocircular sites around (1, 1): every one is at distance² 2. Whichever diagonal
        // the triangulation picks, the tie goes to site 0 wherever the walk starts.
        let d = Diagram::new(&[[2.0, 2.0], [0.0, 0.0], [0.0, 2.0], [2.0, 0.0]]).unwrap();
        for start in 0..4 {
            assert_eq!(d.nearest([1.0, 1.0], start), 0);
        }
        assert_eq!(d.nearest([0.2, 0.1], 0), 1);
    }

    #[test]
    fn twins_share_the_cell_of_the_lowest_index() {
        let d = Diagram::new(&[[1.0, 1.0], [5.0, 1.0], [1.0, 1.0]]).unwrap();
        assert_eq!(d.owner(2), 0);
        assert!(d.neighbours(2).is_empty());
        assert_eq!(d.nearest([1.2, 1.0], 2), 0);
        assert_eq!(d.neighbours(1), &[0]);
    }

    #[test]
    fn collinear_sites_neighbour_along_their_line() {
        // 1,000 sites on one row (spade alone would keep them as a degenerate line): each is
        // adjacent to the sites before and after it, and a point above the line finds the
        // site below it.
        let sites: Vec<[f64; 2]> = (0..1000).map(|i| [0.25 * i as f64, 7.0]).collect();
        let d = Diagram::new(&sites).unwrap();
        let mut n = d.neighbours(500).to_vec();
        n.sort_unstable();
        assert_eq!(n, vec![499, 501]);
        assert_eq!(d.neighbours(0), &[1]);
        assert_eq!(d.nearest([100.1, 90.0], 0), 400);
    }

    #[test]
    fn bad_sites_are_refused_by_index() {
        assert!(Diagram::new(&[]).is_err());
        let e = Diagram::new(&[[0.0, 0.0], [f64::NAN, 1.0]]).unwrap_err();
        assert!(e.starts_with("site 1 is (NaN, 1)"), "{e}");
        // One site and collinear sites are fine.
        assert_eq!(
            Diagram::new(&[[3.0, 4.0]]).unwrap().nearest([0.0, 0.0], 0),
            0
        );
        let d = Diagram::new(&[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]).unwrap();
        assert_eq!(d.nearest([1.9, 5.0], 0), 2);
    }
}
