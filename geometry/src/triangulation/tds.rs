//! The triangulation data structure: topology only (spade's and CGAL's split of topology from geometry).
//!
//! Cells are flat arrays of four vertex handles and four neighbour handles, neighbour `i` being across the face
//! opposite vertex `i`. Handles are `u32` indices; [`INFINITE`] is the vertex at infinity that closes the hull, so
//! every face has exactly two cells. Deleted cells go to a free list and are reused.
//!
//! The insertion algorithm (`insertion.rs`) reads and writes cells only through [`CellRead`] and [`CellWrite`], so
//! the same code runs on the [`Tds`] itself (sequential) and on one thread's share of it (`parallel.rs`).

/// The infinite vertex.
pub const INFINITE: u32 = u32::MAX;
/// No cell.
pub(crate) const NO_CELL: u32 = u32::MAX;

/// One cell: its vertices and its neighbours (neighbour `i` across the face opposite vertex `i`), side by side so
/// that a visit costs one cache line.
/// `repr(C)`: the parallel build (`parallel.rs`) reads a cell as eight `u32`s, vertices first.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(32))]
pub(crate) struct Cell {
    pub v: [u32; 4],
    pub n: [u32; 4],
}

/// Cells, their neighbours and the free list.
#[derive(Clone, Debug, Default)]
pub(crate) struct Tds {
    pub cells: Vec<Cell>,
    pub alive: Vec<bool>,
    pub(crate) free: Vec<u32>,
    pub(crate) live: usize,
    /// A dead slot that is never handed out, for writes that must go somewhere harmless ([`Tds::sink`]).
    pub(crate) sink: Option<u32>,
}

impl Tds {
    /// A new cell with the given vertices and no neighbours yet.
    pub fn create(&mut self, vertices: [u32; 4]) -> u32 {
        self.live += 1;
        let cell = Cell { v: vertices, n: [NO_CELL; 4] };
        if let Some(c) = self.free.pop() {
            self.cells[c as usize] = cell;
            self.alive[c as usize] = true;
            c
        } else {
            if self.cells.len() == self.cells.capacity() {
                // Past the room a build reserves only a repair's few extra cells are needed (more 2-3 flips than
                // 3-2): a sixteenth more, not the doubling of `push`, which would leave the array at twice the cells
                // it holds for as long as the triangulation lives.
                let more = (self.cells.len() / 16).max(1024);
                self.cells.reserve_exact(more);
                self.alive.reserve_exact(more);
            }
            self.cells.push(cell);
            self.alive.push(true);
            (self.cells.len() - 1) as u32
        }
    }

    /// A dead cell slot, never live and never reused, that branch-free code may write neighbours into.
    pub fn sink(&mut self) -> u32 {
        if let Some(s) = self.sink {
            return s;
        }
        self.cells.push(Cell { v: [INFINITE; 4], n: [NO_CELL; 4] });
        self.alive.push(false);
        let s = (self.cells.len() - 1) as u32;
        self.sink = Some(s);
        s
    }

    /// Reserve room for `additional` more cells.
    pub fn reserve(&mut self, additional: usize) {
        self.cells.reserve(additional);
        self.alive.reserve(additional);
    }

    /// Delete a cell (its slot is reused by a later [`Tds::create`]).
    pub fn delete(&mut self, c: u32) {
        debug_assert!(self.alive[c as usize]);
        self.alive[c as usize] = false;
        self.free.push(c);
        self.live -= 1;
    }

    /// Number of live cells.
    pub fn live_cells(&self) -> usize {
        self.live
    }

    /// The slot count (live and free), for per-cell scratch arrays.
    pub fn capacity(&self) -> usize {
        self.cells.len()
    }

    /// Whether the cell has the infinite vertex.
    #[inline]
    pub fn is_infinite(&self, c: u32) -> bool {
        self.cells[c as usize].v.contains(&INFINITE)
    }

    /// The index of `n` among the neighbours of `c`.
    #[inline]
    pub fn index_of_neighbor(&self, c: u32, n: u32) -> Option<usize> {
        self.cells[c as usize].n.iter().position(|&x| x == n)
    }

    /// Iterator over live cell handles.
    pub fn cells(&self) -> impl Iterator<Item = u32> + '_ {
        (0..self.cells.len() as u32).filter(move |&c| self.alive[c as usize])
    }

    /// Link `a` and `b` as neighbours across face `ia` of `a` and face `ib` of `b`.
    #[inline]
    pub fn link(&mut self, a: u32, ia: usize, b: u32, ib: usize) {
        self.cells[a as usize].n[ia] = b;
        self.cells[b as usize].n[ib] = a;
    }
}

/// Read access to cells, as the insertion algorithm needs it.
pub(crate) trait CellRead {
    /// The four vertices of cell `c`.
    fn vertices(&self, c: u32) -> [u32; 4];
    /// The neighbour of `c` across the face opposite vertex `i`.
    fn neighbor(&self, c: u32, i: usize) -> u32;
    /// Whether this store may modify cell `c` (always, except for one thread's share in a parallel build).
    fn owns(&self, c: u32) -> bool;
    /// Whether this store may read cell `c`: what it owns, and cells no thread may modify (always, except for
    /// one thread's share in a parallel build).
    fn readable(&self, c: u32) -> bool;

    /// A hint that cell `c` (any handle, even [`NO_CELL`]) will be read soon; it changes no state.
    #[inline]
    fn prefetch(&self, _c: u32) {}

    /// Whether the cell has the infinite vertex.
    #[inline]
    fn is_infinite(&self, c: u32) -> bool {
        self.vertices(c).contains(&INFINITE)
    }

    /// The index of `n` among the neighbours of `c`.
    #[inline]
    fn index_of(&self, c: u32, n: u32) -> Option<usize> {
        (0..4).find(|&i| self.neighbor(c, i) == n)
    }
}

/// Write access to cells, as the insertion algorithm needs it.
pub(crate) trait CellWrite: CellRead {
    /// A new cell with the given vertices (its neighbours are set by [`CellWrite::link`] before it is read).
    fn create(&mut self, vertices: [u32; 4]) -> u32;
    /// Give back a cell of the cavity.
    fn delete(&mut self, c: u32);
    /// How many more cells [`CellWrite::create`] can hand out.
    fn room(&self) -> usize;
    /// A cell slot that is never live, for writes that must go somewhere harmless.
    fn sink(&mut self) -> u32;
    /// Link `a` and `b` as neighbours across face `ia` of `a` and face `ib` of `b`.
    fn link(&mut self, a: u32, ia: usize, b: u32, ib: usize);
}

impl CellRead for Tds {
    #[inline]
    fn vertices(&self, c: u32) -> [u32; 4] {
        self.cells[c as usize].v
    }
    #[inline]
    fn neighbor(&self, c: u32, i: usize) -> u32 {
        self.cells[c as usize].n[i]
    }
    #[inline]
    fn owns(&self, _c: u32) -> bool {
        true
    }
    #[inline]
    fn readable(&self, _c: u32) -> bool {
        true
    }
    #[inline]
    fn prefetch(&self, c: u32) {
        prefetch(self.cells.as_ptr().wrapping_add(c as usize));
    }
}

/// Ask the processor to start loading the cache line at `at` (no-op off x86-64). A hint only: any address is
/// allowed, since a prefetch never faults and never changes memory.
#[inline(always)]
pub(crate) fn prefetch<T>(at: *const T) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: `_mm_prefetch` reads nothing architecturally visible and cannot fault, whatever the address; SSE is
    // part of the x86-64 baseline.
    unsafe {
        std::arch::x86_64::_mm_prefetch::<{ std::arch::x86_64::_MM_HINT_T0 }>(at as *const i8);
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = at;
}

impl CellWrite for Tds {
    #[inline]
    fn create(&mut self, vertices: [u32; 4]) -> u32 {
        Tds::create(self, vertices)
    }
    #[inline]
    fn delete(&mut self, c: u32) {
        Tds::delete(self, c)
    }
    #[inline]
    fn room(&self) -> usize {
        usize::MAX
    }
    #[inline]
    fn sink(&mut self) -> u32 {
        Tds::sink(self)
    }
    #[inline]
    fn link(&mut self, a: u32, ia: usize, b: u32, ib: usize) {
        Tds::link(self, a, ia, b, ib)
    }
}

/// The sorted vertex triple of face `i` of a cell (the three vertices other than vertex `i`).
#[inline]
pub(crate) fn face_key(v: [u32; 4], i: usize) -> [u32; 3] {
    let mut f = [0u32; 3];
    let mut k = 0;
    for (j, &x) in v.iter().enumerate() {
        if j != i {
            f[k] = x;
            k += 1;
        }
    }
    f.sort_unstable();
    f
}
