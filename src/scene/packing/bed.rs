//! The bed of a deposition: the particles joined to the substrate through the contact
//! network, its top, and the particles that have left it for good.
//!
//! In a box without gravity a particle that rebounds from the bed and flies away
//! upward never comes back: nothing pulls it down. It is not part of the bed, and its
//! kinetic energy must not keep the rest criterion from being met. Such a particle is
//! *escaped* when it has no contact, moves upward, and its bottom is above the bed's
//! top particle by more than the contact range. It stays in the simulation (it may
//! still be hit); it is only left out of the bed's bookkeeping.

/// Which of `n` particles are joined to the wall: those touching it (`wall[i]`) and,
/// transitively, every particle in contact with one of them. `pairs`: the contacts
/// `(i, j)`.
///
/// A breadth-first search over the contact graph, O(n + contacts).
///
/// ```
/// use jkrdem::scene::packing::bed::wall_connected;
/// // 0 on the wall, 1 on 0, 2 on 1; 3 and 4 stuck to each other in the air.
/// let bed = wall_connected(5, [(0, 1), (1, 2), (3, 4)], &[true, false, false, false, false]);
/// assert_eq!(bed, vec![true, true, true, false, false]);
/// ```
pub fn wall_connected(n: usize, pairs: impl IntoIterator<Item = (usize, usize)>, wall: &[bool]) -> Vec<bool> {
    let mut degree = vec![0u32; n + 1];
    let edges: Vec<(usize, usize)> = pairs.into_iter().collect();
    for &(i, j) in &edges {
        degree[i + 1] += 1;
        degree[j + 1] += 1;
    }
    for k in 0..n {
        degree[k + 1] += degree[k];
    }
    let start = degree;
    let mut fill = start.clone();
    let mut adj = vec![0u32; edges.len() * 2];
    for &(i, j) in &edges {
        adj[fill[i] as usize] = j as u32;
        fill[i] += 1;
        adj[fill[j] as usize] = i as u32;
        fill[j] += 1;
    }
    let mut bed: Vec<bool> = (0..n).map(|i| wall.get(i).copied().unwrap_or(false)).collect();
    let mut queue: Vec<usize> = (0..n).filter(|&i| bed[i]).collect();
    while let Some(i) = queue.pop() {
        for &j in &adj[start[i] as usize..start[i + 1] as usize] {
            if !bed[j as usize] {
                bed[j as usize] = true;
                queue.push(j as usize);
            }
        }
    }
    bed
}

/// The highest centre height \[m\] among the bed's particles (`bed[i]`), 0 (the wall)
/// when the bed is empty.
///
/// ```
/// use jkrdem::scene::packing::bed::top;
/// assert_eq!(top(&[1.0, 5.0, 3.0], &[true, false, true]), 3.0);
/// assert_eq!(top(&[1.0], &[false]), 0.0);
/// ```
pub fn top(z: &[f64], bed: &[bool]) -> f64 {
    z.iter().zip(bed).filter(|(_, &b)| b).map(|(&z, _)| z).fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_chain_hanging_from_the_wall_is_all_bed_and_a_floating_cluster_is_not() {
        // A chain 0-1-...-9 from the wall; a ring 10..15 apart; 16 alone.
        let mut pairs: Vec<(usize, usize)> = (0..9).map(|i| (i, i + 1)).collect();
        pairs.extend((10..15).map(|i| (i, i + 1)));
        pairs.push((10, 15));
        let mut wall = vec![false; 17];
        wall[0] = true;
        let bed = wall_connected(17, pairs.clone(), &wall);
        assert!(bed[..10].iter().all(|&b| b));
        assert!(bed[10..].iter().all(|&b| !b));
        // One contact joins the ring to the chain.
        pairs.push((9, 12));
        let bed = wall_connected(17, pairs, &wall);
        assert!(bed[..16].iter().all(|&b| b) && !bed[16]);
    }
}
