//! The level-set sweep.
//!
//! Between two consecutive vertex heights the level set is a set of disjoint contours, each a
//! cycle of crossed edges (an edge is crossed when one end is below the level and one above).
//! The sweep keeps every contour as a doubly linked cyclic list of its crossed edges, in the
//! order the contour passes through the triangles, and a contour label on each edge.
//!
//! Orientation makes the local update exact. Contours are oriented as boundaries of the
//! sublevel set; then, around a vertex `v` whose neighbours are listed counter-clockwise, the
//! contour just below `v` passes through the edges from `v` to its lower neighbours in
//! counter-clockwise order, and the contour just above `v` through the edges to its upper
//! neighbours in clockwise order. The lower neighbours form `k` runs in the link. With `k = 1`
//! (a regular vertex) the run's edges are replaced by the upper run's. With `k >= 2` (a
//! saddle), lower run `i` sits in its contour between two link edges `start_i` and `end_i`,
//! and the upper run `i` (the one after lower run `i`) is spliced in from `start_{i+1}` to
//! `end_i`. Whether that splits or merges contours is decided by the labels: runs in distinct
//! contours merge (the smaller contours are relabelled), two runs of one contour split it (both
//! halves are walked in step until the smaller closes, and only it is relabelled).
//!
//! Only the level set is held: memory follows the largest level set (a few times sqrt(n)
//! edges on real meshes), plus where each vertex finds the edges up to it: a ring buffer of
//! slots over the vertices an edge spans (a slot per vertex when the span is that wide). Each edge's item is listed at its upper vertex; a regular vertex takes one item of
//! its lower star from its slot, the rest around it in the contour, and hands the items over
//! to its upper star in place.
//!
//! Step 3 needs more than the graph: the paths that follow each arc up the surface and the
//! contours where arcs are born. The sweep does not know those (that is `loops`' business);
//! it reports the events they are made of to a [`SweepHook`], with a read-only view of the
//! level set ([`Level`]), and [`run`] passes a hook that does nothing.

use super::{NodeKind, ReebArc, ReebGraph, ReebNode};
use crate::topology::surface::Surface;

const NIL: u32 = u32::MAX;
/// Rings up to this long are scanned at full length (the vector compares are cheaper than
/// a mispredicted loop exit).
const SCAN: usize = 16;

/// A crossed edge in a contour list.
#[derive(Debug, Clone, Copy)]
struct Item {
    next: u32,
    prev: u32,
    contour: u32,
    /// The edge's lower vertex.
    lower: u32,
    /// The edge's upper vertex.
    upper: u32,
    /// The next item of an edge with the same upper vertex (NIL at the end): the lower star
    /// of that vertex, as a list to be found from `Sweep::entry`.
    sibling: u32,
}

#[derive(Debug, Clone, Copy)]
struct Contour {
    arc: u32,
    size: u32,
}

/// What [`run_with`] reports while it sweeps: the events Step 3's lifting (`loops::lift`)
/// is made of. Items are the level set's crossed edges, named by an index that is reused
/// once an edge leaves the level set; `level` shows them as they are at the event.
pub trait SweepHook {
    /// Regular vertex `v` replaces the `len` items of its lower star, `first` and those after
    /// it in their contour, by the items of its upper star. Called before the replacement;
    /// after it `first` is the item of `v`'s first upper star edge (clockwise), the rest of
    /// the lower run's items are reused for the other upper edges or freed.
    fn regular(&mut self, v: u32, level: Level<'_>, first: u32, len: usize);
    /// Arc `arc` ends at critical vertex `v`, whose lower star edges are still items of the
    /// level set, `star_item` among them (in the arc's contour).
    fn arc_ends(&mut self, v: u32, arc: u32, level: Level<'_>, star_item: u32);
    /// Arc `arc` starts at critical vertex `v` with a contour through `item` (an upper star
    /// edge of `v`).
    fn arc_starts(&mut self, v: u32, arc: u32, level: Level<'_>, item: u32);
}

/// The hook of a sweep that only builds the Reeb graph.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoHook;

impl SweepHook for NoHook {
    #[inline]
    fn regular(&mut self, _: u32, _: Level<'_>, _: u32, _: usize) {}
    #[inline]
    fn arc_ends(&mut self, _: u32, _: u32, _: Level<'_>, _: u32) {}
    #[inline]
    fn arc_starts(&mut self, _: u32, _: u32, _: Level<'_>, _: u32) {}
}

/// The level set as a [`SweepHook`] sees it: each live item's neighbour in its contour and
/// its edge's ends.
#[derive(Clone, Copy)]
pub struct Level<'s> {
    items: &'s [Item],
}

impl Level<'_> {
    /// The item after `item` in its contour (contours are cyclic).
    #[inline]
    pub fn next(&self, item: u32) -> u32 {
        self.items[item as usize].next
    }
    /// The lower vertex of `item`'s edge (below the level).
    #[inline]
    pub fn lower(&self, item: u32) -> u32 {
        self.items[item as usize].lower
    }
    /// The upper vertex of `item`'s edge (above the level).
    #[inline]
    pub fn upper(&self, item: u32) -> u32 {
        self.items[item as usize].upper
    }
}

/// Figures about one sweep.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SweepStats {
    /// The largest number of crossed edges held at once.
    pub max_level_set: usize,
    /// Saddles with more than two lower runs (monkey saddles), which need a walk.
    pub multi_saddles: usize,
}

/// The sweep over one surface.
struct Sweep<'a, 'h, H: SweepHook> {
    /// The surface's rings and their offsets, as plain slices for the inner loops.
    link: &'a [u32],
    link_start: &'a [u32],
    items: Vec<Item>,
    free_items: Vec<u32>,
    /// Per vertex not yet swept: the last item created of an edge up to it, plus one (0 for
    /// none, so that the array starts as zeros), at index `v & entry_mask`; the others
    /// follow through `Item::sibling`. A regular vertex needs only one of them: its lower
    /// star edges are consecutive in their contour.
    entry: Vec<u32>,
    /// One less than a power of two above the largest difference between the ends of an
    /// edge: then a vertex's slot is not reused before it is swept (and cleared), and
    /// `entry` is a ring buffer that stays in cache; `usize::MAX` (a slot per vertex) when
    /// that is no smaller than the surface.
    entry_mask: usize,
    contours: Vec<Contour>,
    free_contours: Vec<u32>,
    live: usize,
    graph: ReebGraph,
    stats: SweepStats,
    hook: &'h mut H,
}

/// Runs the sweep over `surface` in the order of its local ids, which is its sweep order
/// (the surfaces of [`Surface::extract_all`] and [`Surface::extract_ordered`] are numbered
/// by height), and returns the Reeb graph and the figures.
///
/// # Complexity
/// O(n) list updates for regular vertices; a merge or split costs the size of the smaller
/// contour involved, a multiple saddle the size of the contours it touches. Memory: the
/// level set (24 bytes an edge), plus 4 bytes per vertex of the widest span from a vertex
/// to its highest neighbour.
pub fn run(surface: &Surface) -> (ReebGraph, SweepStats) {
    run_with(surface, &mut NoHook)
}

/// [`run`], reporting its events to `hook` (Step 3's second sweep).
///
/// # Complexity
/// That of [`run`], plus the hook's.
pub fn run_with<H: SweepHook>(surface: &Surface, hook: &mut H) -> (ReebGraph, SweepStats) {
    let (link, link_start): (&[u32], &[u32]) = (&surface.link, &surface.link_start);
    let n = link_start.len() - 1;
    // Edges up to w are created from its lower neighbours, all within the span below it
    // (measured by the extraction, or else a pass over the rings).
    let cap = (surface.edge_span() as usize + 1).next_power_of_two();
    let entry_mask = if cap < n { cap - 1 } else { usize::MAX };
    let slots = if entry_mask == usize::MAX {
        link_start.len() - 1
    } else {
        entry_mask + 1
    };
    let mut sweep = Sweep {
        link,
        link_start,
        items: Vec::new(),
        free_items: Vec::new(),
        entry: vec![0; slots],
        entry_mask,
        contours: Vec::new(),
        free_contours: Vec::new(),
        live: 0,
        graph: ReebGraph::default(),
        stats: SweepStats::default(),
        hook,
    };
    for v in 0..n as u32 {
        sweep.step(v);
    }
    debug_assert_eq!(
        sweep.live, 0,
        "the level set above the highest vertex is empty"
    );
    (sweep.graph, sweep.stats)
}

/// Slot `i < 2d` of a ring of `d` slots: a subtraction, where `%` would divide on every item.
#[inline]
fn wrap(i: usize, d: usize) -> usize {
    if i >= d {
        i - d
    } else {
        i
    }
}

/// A run of consecutive link slots `start..start + len` (cyclic) around a vertex.
#[derive(Debug, Clone, Copy)]
struct Run {
    start: usize,
    len: usize,
}

impl<'a, H: SweepHook> Sweep<'a, '_, H> {
    /// The neighbours of `v`, counter-clockwise.
    #[inline]
    fn ring(&self, v: u32) -> &'a [u32] {
        let (link, start) = (self.link, self.link_start);
        &link[start[v as usize] as usize..start[v as usize + 1] as usize]
    }

    fn alloc_item(&mut self, lower: u32, upper: u32, sibling: u32) -> u32 {
        let item = Item {
            next: NIL,
            prev: NIL,
            contour: NIL,
            lower,
            upper,
            sibling,
        };
        self.live += 1;
        self.stats.max_level_set = self.stats.max_level_set.max(self.live);
        if let Some(i) = self.free_items.pop() {
            self.items[i as usize] = item;
            i
        } else {
            self.items.push(item);
            (self.items.len() - 1) as u32
        }
    }

    fn free_item(&mut self, i: u32) {
        self.live -= 1;
        self.free_items.push(i);
    }

    fn alloc_contour(&mut self, arc: u32, size: u32) -> u32 {
        let c = Contour { arc, size };
        if let Some(i) = self.free_contours.pop() {
            self.contours[i as usize] = c;
            i
        } else {
            self.contours.push(c);
            (self.contours.len() - 1) as u32
        }
    }

    fn add_node(&mut self, vertex: u32, kind: NodeKind) -> u32 {
        self.graph.nodes.push(ReebNode { vertex, kind });
        (self.graph.nodes.len() - 1) as u32
    }

    fn open_arc(&mut self, lo: u32) -> u32 {
        self.graph.arcs.push(ReebArc { lo, hi: NIL });
        (self.graph.arcs.len() - 1) as u32
    }

    /// Creates the items of the upper star edges at slots `run` of `v`, in clockwise order,
    /// linked to each other; returns (first, last) in contour order.
    fn upper_items(&mut self, v: u32, run: Run, contour: u32) -> (u32, u32) {
        let base = self.link_start[v as usize] as usize;
        let d = self.ring(v).len();
        let (mut first, mut last) = (NIL, NIL);
        for j in (0..run.len).rev() {
            let h = base + wrap(run.start + j, d);
            let w = self.link[h];
            // Listed at w, which finds it when it sweeps its lower star.
            let slot = w as usize & self.entry_mask;
            let it = self.alloc_item(v, w, self.entry[slot].wrapping_sub(1));
            self.entry[slot] = it + 1;
            self.items[it as usize].contour = contour;
            if last == NIL {
                first = it;
            } else {
                self.items[last as usize].next = it;
                self.items[it as usize].prev = last;
            }
            last = it;
        }
        (first, last)
    }

    fn link(&mut self, a: u32, b: u32) {
        self.items[a as usize].next = b;
        self.items[b as usize].prev = a;
    }

    /// The items of `v`'s lower star edges in run `run`, counter-clockwise: the run's first
    /// edge found in `v`'s list, the others after it in its contour.
    fn lower_items(&self, v: u32, run: Run) -> Vec<u32> {
        let first = self.link[self.link_start[v as usize] as usize + run.start];
        let mut it = self.entry[v as usize & self.entry_mask].wrapping_sub(1);
        while self.items[it as usize].lower != first {
            it = self.items[it as usize].sibling;
        }
        let mut items = Vec::with_capacity(run.len);
        for _ in 0..run.len {
            items.push(it);
            it = self.items[it as usize].next;
        }
        items
    }

    /// Relabels the cycle through `start` with `contour`; returns its length.
    fn relabel_cycle(&mut self, start: u32, contour: u32) -> u32 {
        let mut n = 0;
        let mut it = start;
        loop {
            self.items[it as usize].contour = contour;
            n += 1;
            it = self.items[it as usize].next;
            if it == start {
                return n;
            }
        }
    }

    /// The orientation argument of the module docs, checked: a lower run's edges are
    /// consecutive in their contour, entered from the link edge at the run's first vertex and
    /// left by the link edge at its last.
    fn debug_check_run(&self, v: u32, run: Run, start: u32, end: u32) {
        if cfg!(debug_assertions) {
            let items = self.lower_items(v, run);
            for w in items.windows(2) {
                debug_assert_eq!(
                    self.items[w[0] as usize].next, w[1],
                    "star edges are consecutive"
                );
            }
            let base = self.link_start[v as usize] as usize;
            let d = self.ring(v).len();
            let first = self.link[base + run.start];
            let last = self.link[base + (run.start + run.len - 1) % d];
            let (s, e) = (self.items[start as usize], self.items[end as usize]);
            debug_assert!(
                s.lower == first && s.upper != v,
                "run entered by its link edge"
            );
            debug_assert!(e.lower == last && e.upper != v, "run left by its link edge");
        }
    }

    fn step(&mut self, v: u32) {
        self.sweep_vertex(v);
        // Its lower star is gone: the slot is free for a vertex further up.
        self.entry[v as usize & self.entry_mask] = 0;
    }

    fn sweep_vertex(&mut self, v: u32) {
        let nb = self.ring(v);
        let d = nb.len();
        if d <= 64 {
            // The common case without allocation: the lower link as a bit mask; a regular
            // vertex has one run, i.e. one lower slot whose predecessor is upper.
            let mut mask = 0u64;
            let base = self.link_start[v as usize] as usize;
            // Local ids are heights: a neighbour is lower when its id is smaller.
            match self.link.get(base..base + SCAN) {
                // Past the ring the slots are other vertices' (masked off below).
                Some(window) if d <= SCAN => {
                    let mut m = 0u32;
                    for (j, &w) in window.iter().enumerate() {
                        m |= ((w < v) as u32) << j;
                    }
                    mask = m as u64;
                }
                _ => {
                    for (j, &w) in nb.iter().enumerate() {
                        mask |= ((w < v) as u64) << j;
                    }
                }
            }
            let full = if d == 64 { u64::MAX } else { (1u64 << d) - 1 };
            mask &= full;
            let prev = ((mask << 1) | (mask >> (d - 1))) & full;
            let run_starts = mask & !prev;
            if mask != 0 && mask != full && run_starts.count_ones() == 1 {
                let start = run_starts.trailing_zeros() as usize;
                let len = mask.count_ones() as usize;
                let low = Run { start, len };
                let up = Run {
                    start: (start + len) % d,
                    len: d - len,
                };
                return self.regular(v, low, up);
            }
        }
        let lower: Vec<bool> = nb.iter().map(|&w| w < v).collect();
        let nlow = lower.iter().filter(|&&b| b).count();
        if nlow == 0 {
            return self.minimum(v, d);
        }
        if nlow == d {
            return self.maximum(v, d);
        }
        // Runs, starting at a lower slot whose predecessor is upper.
        let s0 = (0..d)
            .find(|&j| lower[j] && !lower[(j + d - 1) % d])
            .expect("mixed link");
        let mut lows: Vec<Run> = Vec::new();
        let mut ups: Vec<Run> = Vec::new();
        let mut j = 0;
        while j < d {
            let is_low = lower[(s0 + j) % d];
            let start = j;
            while j < d && lower[(s0 + j) % d] == is_low {
                j += 1;
            }
            let run = Run {
                start: (s0 + start) % d,
                len: j - start,
            };
            if is_low {
                lows.push(run);
            } else {
                ups.push(run);
            }
        }
        debug_assert_eq!(lows.len(), ups.len());
        if lows.len() == 1 {
            self.regular(v, lows[0], ups[0]);
        } else {
            self.saddle(v, &lows, &ups);
        }
    }

    fn minimum(&mut self, v: u32, d: usize) {
        let node = self.add_node(v, NodeKind::Minimum);
        let arc = self.open_arc(node);
        let c = self.alloc_contour(arc, d as u32);
        let (first, last) = self.upper_items(v, Run { start: 0, len: d }, c);
        self.link(last, first);
        self.start_arc(v, arc, first);
    }

    fn maximum(&mut self, v: u32, d: usize) {
        let node = self.add_node(v, NodeKind::Maximum);
        let items = self.lower_items(v, Run { start: 0, len: d });
        let c = self.items[items[0] as usize].contour;
        debug_assert_eq!(
            self.contours[c as usize].size as usize, d,
            "a maximum's contour is its star"
        );
        let arc = self.contours[c as usize].arc;
        self.end_arc(v, arc, items[0]);
        self.graph.arcs[arc as usize].hi = node;
        for it in items {
            self.free_item(it);
        }
        self.free_contours.push(c);
    }

    fn regular(&mut self, v: u32, low: Run, up: Run) {
        // Any lower star edge will do: the run is the stretch of the contour around it whose
        // edges end at v.
        let e = self.entry[v as usize & self.entry_mask].wrapping_sub(1);
        let mut first = e;
        loop {
            let p = self.items[first as usize].prev;
            if self.items[p as usize].upper != v {
                break;
            }
            first = p;
        }
        let start = self.items[first as usize].prev;
        let c = self.items[e as usize].contour;
        self.hook
            .regular(v, Level { items: &self.items }, first, low.len);
        if cfg!(debug_assertions) {
            let mut it = first;
            for _ in 0..low.len {
                it = self.items[it as usize].next;
            }
            self.debug_check_run(v, low, start, it);
        }
        // The upper star edges, clockwise, take over the lower ones' items in contour order
        // as far as those go: the items stay linked to each other and keep their contour.
        let base = self.link_start[v as usize] as usize;
        let d = self.ring(v).len();
        let (mut it, mut prev) = (first, start);
        for k in 0..up.len {
            let w = self.link[base + wrap(up.start + up.len - 1 - k, d)];
            // Listed at w, which finds it when it sweeps its lower star.
            let slot = w as usize & self.entry_mask;
            let sibling = self.entry[slot].wrapping_sub(1);
            let item = if k < low.len {
                let reused = it;
                it = self.items[reused as usize].next;
                let x = &mut self.items[reused as usize];
                (x.lower, x.upper, x.sibling) = (v, w, sibling);
                reused
            } else {
                let fresh = self.alloc_item(v, w, sibling);
                self.items[fresh as usize].contour = c;
                self.link(prev, fresh);
                fresh
            };
            self.entry[slot] = item + 1;
            debug_assert!(
                k > 0 || item == first,
                "the hook's contract: first stays first"
            );
            prev = item;
        }
        for _ in up.len..low.len {
            let next = self.items[it as usize].next;
            self.free_item(it);
            it = next;
        }
        // Past the lower run.
        let end = it;
        self.link(prev, end);
        let size = &mut self.contours[c as usize].size;
        *size = *size + up.len as u32 - low.len as u32;
    }

    fn saddle(&mut self, v: u32, lows: &[Run], ups: &[Run]) {
        let k = lows.len();
        if k > 2 {
            self.stats.multi_saddles += 1;
        }
        let node = self.add_node(v, NodeKind::Saddle);
        let runs: Vec<Vec<u32>> = lows.iter().map(|&r| self.lower_items(v, r)).collect();
        let starts: Vec<u32> = runs
            .iter()
            .map(|r| self.items[r[0] as usize].prev)
            .collect();
        let ends: Vec<u32> = runs
            .iter()
            .map(|r| self.items[*r.last().unwrap() as usize].next)
            .collect();
        let old: Vec<u32> = runs
            .iter()
            .map(|r| self.items[r[0] as usize].contour)
            .collect();
        for i in 0..k {
            self.debug_check_run(v, lows[i], starts[i], ends[i]);
        }
        let mut distinct: Vec<u32> = old.clone();
        distinct.sort_unstable();
        distinct.dedup();
        // Arcs of the contours below end here (paths are completed before the surgery).
        for &c in &distinct {
            let arc = self.contours[c as usize].arc;
            let i = old.iter().position(|&o| o == c).unwrap();
            self.end_arc(v, arc, runs[i][0]);
            self.graph.arcs[arc as usize].hi = node;
        }
        let removed: u32 = lows.iter().map(|r| r.len as u32).sum();
        let added: u32 = ups.iter().map(|r| r.len as u32).sum();
        let total: u32 = distinct
            .iter()
            .map(|&c| self.contours[c as usize].size)
            .sum();
        for run in &runs {
            for &it in run {
                self.free_item(it);
            }
        }
        // Merge when every run is in its own contour: the largest keeps its label.
        let merge = distinct.len() == k;
        let keep = if merge {
            *distinct
                .iter()
                .max_by_key(|&&c| (self.contours[c as usize].size, std::cmp::Reverse(c)))
                .unwrap()
        } else if k == 2 {
            old[0]
        } else {
            NIL
        };
        // Upper run i goes from start_{i+1} to end_i.
        let mut pieces = Vec::with_capacity(k);
        for i in 0..k {
            let (f, l) = self.upper_items(v, ups[i], keep);
            self.link(starts[(i + 1) % k], f);
            self.link(l, ends[i]);
            pieces.push(f);
        }
        // The new contours, each with an item of it (an upper star edge of v).
        let size = total - removed + added;
        let new = if merge {
            self.merge_into(keep, &old, &starts, &ends, size);
            vec![(keep, pieces[0])]
        } else if k == 2 {
            self.split(keep, &pieces, size)
        } else {
            self.relabel_pieces(&distinct, &pieces)
        };
        for (c, item) in new {
            let arc = self.open_arc(node);
            self.contours[c as usize].arc = arc;
            self.start_arc(v, arc, item);
        }
    }

    /// A merge at a saddle: every lower run was in a contour of its own, and all of them
    /// become `keep` (the largest), of `size` crossed edges.
    fn merge_into(&mut self, keep: u32, old: &[u32], starts: &[u32], ends: &[u32], size: u32) {
        for i in 0..old.len() {
            if old[i] != keep {
                // The rest of contour old[i] runs from end_i to start_i.
                let mut it = ends[i];
                loop {
                    self.items[it as usize].contour = keep;
                    if it == starts[i] {
                        break;
                    }
                    it = self.items[it as usize].next;
                }
                self.free_contours.push(old[i]);
            }
        }
        self.contours[keep as usize].size = size;
    }

    /// A split at a saddle: one contour `keep`, two runs, and `size` crossed edges after it.
    /// Both halves are walked in step from the upper `pieces`, and the smaller is relabelled;
    /// returns the new contours, each with an item of it.
    fn split(&mut self, keep: u32, pieces: &[u32], size: u32) -> Vec<(u32, u32)> {
        let (mut a, mut b) = (pieces[0], pieces[1]);
        let mut n = 1u32;
        let smaller = loop {
            a = self.items[a as usize].next;
            b = self.items[b as usize].next;
            if a == pieces[0] {
                break 0;
            }
            if b == pieces[1] {
                break 1;
            }
            n += 1;
        };
        let fresh = self.alloc_contour(NIL, n);
        self.relabel_cycle(pieces[smaller], fresh);
        let other = pieces[1 - smaller];
        if self.items[other as usize].contour == fresh {
            // Both pieces in one cycle: no split after all (cannot happen on an
            // orientable surface; kept so that a bad input cannot corrupt the labels).
            self.free_contours.push(keep);
            vec![(fresh, pieces[smaller])]
        } else {
            self.contours[keep as usize].size = size - n;
            vec![(fresh, pieces[smaller]), (keep, other)]
        }
    }

    /// A multiple saddle whose runs share contours: the `distinct` contours below are freed
    /// and every new cycle through the upper `pieces` is walked and labelled; returns them,
    /// each with an item of it.
    fn relabel_pieces(&mut self, distinct: &[u32], pieces: &[u32]) -> Vec<(u32, u32)> {
        for &c in distinct {
            self.free_contours.push(c);
        }
        let mut new = Vec::new();
        for &p in pieces {
            if self.items[p as usize].contour != NIL {
                continue;
            }
            let c = self.alloc_contour(NIL, 0);
            let n = self.relabel_cycle(p, c);
            self.contours[c as usize].size = n;
            new.push((c, p));
        }
        new
    }

    fn end_arc(&mut self, v: u32, arc: u32, star_item: u32) {
        let level = Level { items: &self.items };
        self.hook.arc_ends(v, arc, level, star_item);
    }

    fn start_arc(&mut self, v: u32, arc: u32, item: u32) {
        let level = Level { items: &self.items };
        self.hook.arc_starts(v, arc, level, item);
    }
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::super::testing::{local_edges, surface, torus};
    use super::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]
        /// On tori of several grids and along random directions: one independent cycle, and
        /// the minima and maxima found by the sweep are the vertices whose neighbours (by the
        /// input triangles) are all above, or all below.
        #[test]
        fn a_torus_has_one_cycle_and_its_extrema_as_nodes(
            m in 5usize..12,
            n in 3usize..8,
            d in (-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0),
        ) {
            let len = (d.0 * d.0 + d.1 * d.1 + d.2 * d.2).sqrt();
            prop_assume!(len > 0.1);
            let dir = [d.0 / len, d.1 / len, d.2 / len];
            let mesh = torus(m, n);
            let s = surface(&mesh, dir);
            let (graph, stats) = run(&s);
            prop_assert_eq!(graph.cycle_rank(), 1);
            let nv = s.vertex_count();
            let (mut above, mut below) = (vec![true; nv], vec![true; nv]);
            for (a, b) in local_edges(&mesh, &s) {
                // a < b: b is above a (local ids are heights).
                above[b as usize] = false;
                below[a as usize] = false;
            }
            let count = |kind| graph.nodes.iter().filter(|x| x.kind == kind).count();
            prop_assert_eq!(count(NodeKind::Minimum), above.iter().filter(|&&x| x).count());
            prop_assert_eq!(count(NodeKind::Maximum), below.iter().filter(|&&x| x).count());
            // Nodes in sweep order; every arc closed, and going up.
            prop_assert!(graph.nodes.windows(2).all(|w| w[0].vertex < w[1].vertex));
            for arc in &graph.arcs {
                prop_assert!(arc.hi != NIL);
                let (lo, hi) = (graph.nodes[arc.lo as usize], graph.nodes[arc.hi as usize]);
                prop_assert!(lo.vertex < hi.vertex);
            }
            prop_assert!(stats.max_level_set > 0 && stats.max_level_set <= 3 * m * n);
        }
    }
}
