//! Gutters: texels outside every chart filled from their neighbours, so that a renderer's
//! bilinear and mip-mapped samples near a chart's edge do not blend in black.

/// Fills, in `passes` rings, each texel of `rgb` (RGB rows of `width`) that `filled` marks
/// empty with the mean of its filled neighbours (of the eight around it) of the ring before;
/// a texel with none stays as it is (zero) for the next ring. Ring `k` is the texels `k` steps
/// (of the eight directions) from the nearest filled texel, found breadth first from the ring
/// before, so the whole fill visits each texel a bounded number of times, however wide the
/// gutter. Each ring reads only the rings before it: the same bits at any thread count.
pub(super) fn dilate(rgb: &mut [f32], filled: &[bool], width: usize, passes: u32) {
    let height = filled.len() / width.max(1);
    if width == 0 || filled.iter().all(|&f| f) || !filled.iter().any(|&f| f) {
        return;
    }
    // The ring of each texel: 0 filled, `EMPTY` not reached yet.
    const EMPTY: u32 = u32::MAX;
    let mut ring: Vec<u32> = filled.iter().map(|&f| if f { 0 } else { EMPTY }).collect();
    // The last ring's texels, from which the next is found: at first the filled texels with an
    // empty neighbour.
    let neighbours = |t: usize| {
        let (x, y) = ((t % width) as i64, (t / width) as i64);
        (-1..=1i64).flat_map(move |dy| {
            (-1..=1i64).filter_map(move |dx| {
                let (nx, ny) = (x + dx, y + dy);
                ((dx, dy) != (0, 0)
                    && nx >= 0
                    && ny >= 0
                    && nx < width as i64
                    && ny < height as i64)
                    .then(|| ny as usize * width + nx as usize)
            })
        })
    };
    let mut last: Vec<usize> = (0..filled.len())
        .filter(|&t| filled[t] && neighbours(t).any(|n| !filled[n]))
        .collect();
    let mut next = Vec::new();
    for k in 1..=passes {
        next.clear();
        for &t in &last {
            for n in neighbours(t) {
                if ring[n] == EMPTY {
                    ring[n] = k;
                    next.push(n);
                }
            }
        }
        if next.is_empty() {
            return;
        }
        // In the order of the old scans, so the rounding of each mean is theirs: each texel's
        // mean reads its neighbours of earlier rings, in the same order, whatever the order of
        // the ring.
        for &t in &next {
            let mut sum = [0.0f64; 3];
            let mut count = 0u32;
            for n in neighbours(t) {
                if ring[n] < k {
                    for c in 0..3 {
                        sum[c] += f64::from(rgb[3 * n + c]);
                    }
                    count += 1;
                }
            }
            let mean = sum.map(|s| (s / f64::from(count)) as f32);
            rgb[3 * t..3 * t + 3].copy_from_slice(&mean);
        }
        std::mem::swap(&mut last, &mut next);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rayon::prelude::*;

    /// The fill ring by ring, each ring a scan of every texel still empty: the oracle of
    /// [`dilate`]. Fills, in `passes` rings, each texel of `rgb` (RGB rows of `width`) that `filled` marks
    /// empty with the mean of its filled neighbours (of the eight around it) of the ring before;
    /// a texel with none stays as it is (zero) for the next ring. Each ring reads only the rings
    /// before it: the same bits at any thread count.
    fn dilate_by_rings(rgb: &mut [f32], filled: &[bool], width: usize, passes: u32) {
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

    /// The breadth-first fill gives the ring scans' bits: on small textures of random charts
    /// (blobs, lines, single texels, none, all), random values, any number of rings.
    #[test]
    fn the_breadth_first_fill_is_the_ring_scans_bit_for_bit() {
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        for case in 0..300 {
            let width = 1 + (next() % 23) as usize;
            let height = 1 + (next() % 19) as usize;
            let n = width * height;
            let density = next() % 100;
            let filled: Vec<bool> = match case % 5 {
                0 => vec![false; n],
                1 => vec![true; n],
                _ => (0..n).map(|_| next() % 100 < density).collect(),
            };
            let rgb: Vec<f32> = (0..3 * n)
                .map(|_| (next() % 1_000_000) as f32 * 1e-3 + 1e-7)
                .collect();
            for passes in [0, 1, 2, 3, 5, 40] {
                let (mut fast, mut slow) = (rgb.clone(), rgb.clone());
                dilate(&mut fast, &filled, width, passes);
                dilate_by_rings(&mut slow, &filled, width, passes);
                let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(
                    bits(&fast),
                    bits(&slow),
                    "case {case}: {width} x {height}, {passes} rings"
                );
            }
        }
    }
}
