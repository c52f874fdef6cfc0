//! Gutters: texels outside every chart filled from their neighbours, so that a renderer's
//! bilinear and mip-mapped samples near a chart's edge do not blend in black.

use rayon::prelude::*;

/// Fills, in `passes` rings, each texel of `rgb` (RGB rows of `width`) that `filled` marks
/// empty with the mean of its filled neighbours (of the eight around it) of the ring before;
/// a texel with none stays as it is (zero) for the next ring. Each ring reads only the rings
/// before it: the same bits at any thread count.
pub(super) fn dilate(rgb: &mut [f32], filled: &[bool], width: usize, passes: u32) {
    let height = filled.len() / width.max(1);
    let mut empty: Vec<u32> = (0..filled.len() as u32)
        .filter(|&t| !filled[t as usize])
        .collect();
    if empty.is_empty() || empty.len() == filled.len() {
        return;
    }
    let mut filled = filled.to_vec();
    for _ in 0..passes {
        let ring: Vec<Option<[f32; 3]>> = empty
            .par_iter()
            .map(|&t| {
                let (x, y) = ((t as usize % width) as i64, (t as usize / width) as i64);
                let mut sum = [0.0f64; 3];
                let mut n = 0u32;
                for dy in -1..=1i64 {
                    for dx in -1..=1i64 {
                        let (nx, ny) = (x + dx, y + dy);
                        if (dx, dy) == (0, 0)
                            || nx < 0
                            || ny < 0
                            || nx >= width as i64
                            || ny >= height as i64
                        {
                            continue;
                        }
                        let i = ny as usize * width + nx as usize;
                        if filled[i] {
                            for c in 0..3 {
                                sum[c] += f64::from(rgb[3 * i + c]);
                            }
                            n += 1;
                        }
                    }
                }
                (n > 0).then(|| sum.map(|s| (s / f64::from(n)) as f32))
            })
            .collect();
        if ring.iter().all(Option::is_none) {
            return;
        }
        let mut still = Vec::with_capacity(empty.len());
        for (&t, value) in empty.iter().zip(&ring) {
            match value {
                Some(v) => {
                    rgb[3 * t as usize..3 * t as usize + 3].copy_from_slice(v);
                    filled[t as usize] = true;
                }
                None => still.push(t),
            }
        }
        empty = still;
        if empty.is_empty() {
            return;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_ring_takes_its_neighbours_mean_and_the_next_ring_that() {
        // A 5 x 1 strip: texels 0 and 1 filled, the rest empty.
        let mut rgb = vec![0.0; 15];
        rgb[..6].copy_from_slice(&[1.0, 2.0, 3.0, 3.0, 4.0, 5.0]);
        let filled = [true, true, false, false, false];
        dilate(&mut rgb, &filled, 5, 2);
        assert_eq!(&rgb[6..9], &[3.0, 4.0, 5.0]);
        assert_eq!(&rgb[9..12], &[3.0, 4.0, 5.0]);
        assert_eq!(&rgb[12..15], &[0.0, 0.0, 0.0]);
    }
}
