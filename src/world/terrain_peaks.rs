//! A pyramid of highest heights over a terrain's grid, for the objective's
//! test of whether a chunk of the path may reach below the ground: a box's
//! highest ground from at most 3 x 3 blocks of one level, not a scan of its
//! cells.

/// One level of [`Terrain`]'s pyramid of highest heights.
#[derive(Clone)]
pub(super) struct Peaks {
    nx: usize,
    ny: usize,
    highest_m: Vec<f64>,
}

/// The pyramid of highest heights: level 0's block (bi, bj) holds cells
/// 2bi..2bi+1 x 2bj..2bj+1, so grid points 2bi..=2bi+2; each level above
/// takes the highest of four blocks of the one below.
pub(super) fn peaks(nx: usize, ny: usize, heights_m: &[f64]) -> Vec<Peaks> {
    let (cx, cy) = (nx - 1, ny - 1);
    let mut level = Peaks {
        nx: cx.div_ceil(2),
        ny: cy.div_ceil(2),
        highest_m: Vec::new(),
    };
    for bj in 0..level.ny {
        for bi in 0..level.nx {
            let mut best = f64::NEG_INFINITY;
            for j in 2 * bj..=(2 * bj + 2).min(ny - 1) {
                for i in 2 * bi..=(2 * bi + 2).min(nx - 1) {
                    best = best.max(heights_m[j * nx + i]);
                }
            }
            level.highest_m.push(best);
        }
    }
    let mut out = vec![level];
    while let Some(below) = out.last().filter(|l| l.nx > 1 || l.ny > 1) {
        let mut up = Peaks {
            nx: below.nx.div_ceil(2),
            ny: below.ny.div_ceil(2),
            highest_m: Vec::new(),
        };
        for bj in 0..up.ny {
            for bi in 0..up.nx {
                let mut best = f64::NEG_INFINITY;
                for j in 2 * bj..(2 * bj + 2).min(below.ny) {
                    for i in 2 * bi..(2 * bi + 2).min(below.nx) {
                        best = best.max(below.highest_m[j * below.nx + i]);
                    }
                }
                up.highest_m.push(best);
            }
        }
        out.push(up);
    }
    out
}

/// The highest height over cells `i0..=i1` x `j0..=j1` (cell i spans grid
/// points i and i + 1), or a little more, never less: from the level whose
/// blocks are at least half as wide as the span, so the cells touch at most
/// three blocks a side. `None` when no level is that wide.
pub(super) fn highest_in_cells(levels: &[Peaks], (i0, i1): (usize, usize), (j0, j1): (usize, usize)) -> Option<f64> {
    let span = (i1 - i0).max(j1 - j0) + 1;
    // Level L's blocks are 2^(L + 1) cells a side: the finest at least span / 2.
    let shift = ((usize::BITS - (span.div_ceil(2) - 1).leading_zeros()) as usize).max(1);
    let level = levels.get(shift - 1)?;
    let (bi0, bi1) = (i0 >> shift, i1 >> shift);
    let (bj0, bj1) = (j0 >> shift, j1 >> shift);
    let mut best = f64::NEG_INFINITY;
    for bj in bj0..=bj1 {
        for bi in bi0..=bi1 {
            best = best.max(level.highest_m[bj * level.nx + bi]);
        }
    }
    Some(best)
}
