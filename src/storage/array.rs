//! Large arrays that live on the heap or in a spill file, behind one slice type.
//!
//! Every array whose length grows with the mesh (positions, triangles, adjacency, sort keys,
//! per-vertex labels, the scratch of the shortest-path trees) is an [`Array`] allocated from a
//! [`Store`]. The store decides where it lives: on the heap while the arrays it has handed out
//! fit its heap share of the memory budget, otherwise in an unnamed file in the work
//! directory, mapped shared, as fixed-width little-endian records. A shared file mapping is
//! page cache, not anonymous memory: the kernel writes its pages back and drops them under
//! pressure, and it does not count against `RLIMIT_DATA`.
//!
//! The algorithms only ever see `&[T]` and `&mut [T]`, so a computation gives the same bytes
//! whichever backing each array has: bounded-memory runs are the in-memory code path.
//!
//! Spill files are created with `O_TMPFILE` (through [`tempfile::tempfile_in`]): they have no
//! name, so a killed process leaves nothing behind in the work directory and no other process
//! can open them.

use std::fmt;
use std::fs::File;
use std::ops::{Deref, DerefMut};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

use bytemuck::Pod;

use crate::error::{Error, Result};

/// Where the [`Array`]s of one computation live, and how much of the heap they may take.
///
/// Cheap to clone (a reference count); clones share the accounting.
#[derive(Clone)]
pub struct Store(Arc<Inner>);

struct Inner {
    /// The memory budget (`None`: unbounded).
    budget: Option<u64>,
    /// Bytes of arrays allowed on the heap at once (`u64::MAX`: no limit).
    heap_limit: u64,
    heap_used: AtomicU64,
    heap_peak: AtomicU64,
    spilled: AtomicU64,
    spilled_now: AtomicU64,
    spilled_peak: AtomicU64,
    /// Arrays that should have spilled but whose file could not be made.
    fallbacks: AtomicU64,
    /// The directory of spill files; only unnamed files are made in it.
    dir: Option<PathBuf>,
    /// The first spill file that could not be made or reserved ([`Store::check`]).
    fault: Mutex<Option<SpillFault>>,
}

/// Why a spill file could not be had.
#[derive(Debug, Clone)]
struct SpillFault {
    needed: u64,
    free: Option<u64>,
    reason: String,
}

/// Figures of a store's use, for `--stats`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct StoreStats {
    /// The most bytes of arrays on the heap at once.
    pub heap_peak: u64,
    /// Bytes of arrays that went to spill files, in all.
    pub spilled: u64,
    /// The most bytes of arrays in spill files at once.
    pub spilled_peak: u64,
    /// Arrays that could not be spilled (the file could not be made) and stayed on the heap.
    pub fallbacks: u64,
}

impl fmt::Debug for Store {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Store")
            .field("heap_limit", &self.0.heap_limit)
            .field("work_dir", &self.work_dir())
            .finish()
    }
}

impl Default for Store {
    fn default() -> Self {
        Store::in_memory()
    }
}

impl Store {
    /// A store that keeps every array on the heap.
    pub fn in_memory() -> Store {
        Store::with(u64::MAX, None)
    }

    fn with(heap_limit: u64, dir: Option<PathBuf>) -> Store {
        Store(Arc::new(Inner {
            budget: None,
            heap_limit,
            heap_used: AtomicU64::new(0),
            heap_peak: AtomicU64::new(0),
            spilled: AtomicU64::new(0),
            spilled_now: AtomicU64::new(0),
            spilled_peak: AtomicU64::new(0),
            fallbacks: AtomicU64::new(0),
            dir,
            fault: Mutex::new(None),
        }))
    }

    /// A store for a memory budget of `budget` bytes: its heap arrays stay under
    /// [`super::budget::heap_share`] of it; larger demands go to unnamed files in
    /// `work_dir`, or in the system's temporary directory ([`std::env::temp_dir`]: `TMPDIR`
    /// or `/tmp`) when `work_dir` is `None`. The files have no name, so no directory of
    /// their own is needed, and nothing is left even when the process is killed. Half the budget is for the stages' own working memory
    /// ([`Store::working_memory`]).
    ///
    /// # Errors
    /// [`Error::Options`] when the directory does not exist or a file cannot be made in it.
    pub fn bounded(budget: u64, work_dir: Option<&Path>) -> Result<Store> {
        let heap_limit = super::budget::heap_share(budget);
        let dir = match work_dir {
            Some(p) => {
                if !p.is_dir() {
                    return Err(Error::Options(format!(
                        "the work directory {} does not exist",
                        p.display()
                    )));
                }
                p.to_path_buf()
            }
            None => std::env::temp_dir(),
        };
        // Fail now rather than at the first spill.
        tempfile::tempfile_in(&dir).map_err(|e| {
            Error::Options(format!(
                "cannot make files in the work directory {}: {e}",
                dir.display()
            ))
        })?;
        let mut store = Store::with(heap_limit, Some(dir));
        if let Some(inner) = Arc::get_mut(&mut store.0) {
            inner.budget = Some(budget);
        }
        Ok(store)
    }

    /// The memory budget, if the store has one.
    pub fn budget(&self) -> Option<u64> {
        self.0.budget
    }

    /// Working memory a stage may take on the heap besides the arrays (half the budget);
    /// `None` for an in-memory store (no bound).
    pub fn working_memory(&self) -> Option<u64> {
        self.0.budget.map(|b| b / 2)
    }

    /// The largest run an external sort should sort at once: a quarter of the heap share
    /// (no limit for an in-memory store).
    pub fn run_bytes(&self) -> u64 {
        if self.0.dir.is_none() {
            u64::MAX
        } else {
            self.0.heap_limit / 4
        }
    }

    /// The directory of spill files, if the store may spill.
    pub fn work_dir(&self) -> Option<&Path> {
        self.0.dir.as_deref()
    }

    /// The first failure to make or reserve a spill file, as an error naming the work
    /// directory, the bytes needed and the bytes free there (the file system is full, as a
    /// rule). The array that failed stayed on the heap, so the computation went on; the
    /// stages call this at each phase and the command line before it writes anything.
    ///
    /// # Errors
    /// [`Error::WorkDir`] when a spill file could not be had.
    pub fn check(&self) -> Result<()> {
        let fault = self.0.fault.lock().map(|f| f.clone()).unwrap_or(None);
        match (fault, &self.0.dir) {
            (Some(f), Some(dir)) => Err(Error::WorkDir {
                path: dir.clone(),
                needed: f.needed,
                free: f.free,
                reason: f.reason,
            }),
            _ => Ok(()),
        }
    }

    /// Records the first spill failure for [`Store::check`].
    fn fail(&self, needed: u64, e: &std::io::Error) {
        self.0.fallbacks.fetch_add(1, Ordering::Relaxed);
        if let Ok(mut f) = self.0.fault.lock() {
            if f.is_none() {
                *f = Some(SpillFault {
                    needed,
                    free: self.0.dir.as_deref().and_then(free_bytes),
                    reason: e.to_string(),
                });
            }
        }
    }

    /// The store's figures so far.
    pub fn stats(&self) -> StoreStats {
        StoreStats {
            heap_peak: self.0.heap_peak.load(Ordering::Relaxed),
            spilled: self.0.spilled.load(Ordering::Relaxed),
            spilled_peak: self.0.spilled_peak.load(Ordering::Relaxed),
            fallbacks: self.0.fallbacks.load(Ordering::Relaxed),
        }
    }

    /// `n` zeroed records.
    pub fn zeroed<T: Pod>(&self, n: usize) -> Array<T> {
        let mut a = self.with_capacity(n);
        match &mut a.data {
            Data::Heap(v) => v.resize(n, T::zeroed()),
            // A new file or anonymous map reads as zeros.
            Data::File { .. } | Data::Anon(_) => {}
        }
        a.len = n;
        a
    }

    /// `n` copies of `value`.
    pub fn filled<T: Pod>(&self, n: usize, value: T) -> Array<T> {
        let mut a = self.zeroed(n);
        if bytemuck::bytes_of(&value).iter().any(|&b| b != 0) {
            a.fill(value);
        }
        a
    }

    /// An empty array with room for `n` records.
    pub fn with_capacity<T: Pod>(&self, n: usize) -> Array<T> {
        let mut a = Array {
            data: Data::Heap(Vec::new()),
            len: 0,
            charged: 0,
            store: self.clone(),
        };
        a.reserve_exact(n);
        a
    }

    /// The records of `v`, moved to a file when they do not fit the heap share.
    pub fn from_vec<T: Pod>(&self, v: Vec<T>) -> Array<T> {
        let bytes = byte_len::<T>(v.capacity());
        if self.take_heap(bytes) {
            return Array {
                len: v.len(),
                data: Data::Heap(v),
                charged: bytes,
                store: self.clone(),
            };
        }
        let mut a = self.with_capacity(v.len());
        a.extend_from_slice(&v);
        a
    }

    /// The records `f(0), f(1), ..., f(n - 1)`.
    pub fn from_fn<T: Pod>(&self, n: usize, mut f: impl FnMut(usize) -> T) -> Array<T> {
        let mut a = self.zeroed(n);
        for (i, x) in a.iter_mut().enumerate() {
            *x = f(i);
        }
        a
    }

    /// The records of `it`, in order.
    pub fn collect<T: Pod>(&self, it: impl IntoIterator<Item = T>) -> Array<T> {
        let it = it.into_iter();
        let mut a = self.with_capacity(it.size_hint().0);
        for x in it {
            a.push(x);
        }
        a
    }

    fn take_heap(&self, bytes: u64) -> bool {
        let inner = &self.0;
        if inner.dir.is_none() || inner.heap_limit == u64::MAX {
            inner.heap_used.fetch_add(bytes, Ordering::Relaxed);
            note_peak(&inner.heap_peak, &inner.heap_used);
            return true;
        }
        let mut used = inner.heap_used.load(Ordering::Relaxed);
        loop {
            if used.saturating_add(bytes) > inner.heap_limit {
                return false;
            }
            match inner.heap_used.compare_exchange_weak(
                used,
                used + bytes,
                Ordering::Relaxed,
                Ordering::Relaxed,
            ) {
                Ok(_) => {
                    note_peak(&inner.heap_peak, &inner.heap_used);
                    return true;
                }
                Err(now) => used = now,
            }
        }
    }

    fn give_heap(&self, bytes: u64) {
        self.0.heap_used.fetch_sub(bytes, Ordering::Relaxed);
    }

    /// A spill file of `bytes` bytes (at least one page, so that it can be mapped).
    fn spill_file(&self, bytes: u64) -> Option<(File, memmap2::MmapMut)> {
        let dir = self.0.dir.as_ref()?;
        let bytes = bytes.max(4096);
        let make = || -> std::io::Result<(File, memmap2::MmapMut)> {
            let file = tempfile::tempfile_in(dir)?;
            file.set_len(bytes)?;
            reserve(&file, 0, bytes)?;
            // SAFETY: the file is unnamed (O_TMPFILE) and private to this process, so no
            // other process can change or truncate it while it is mapped; it is only resized
            // through `Array::grow`, which drops the old map first.
            let map = unsafe { memmap2::MmapMut::map_mut(&file)? };
            Ok((file, map))
        };
        match make() {
            Ok(x) => {
                let inner = &self.0;
                inner.spilled.fetch_add(bytes, Ordering::Relaxed);
                inner.spilled_now.fetch_add(bytes, Ordering::Relaxed);
                note_peak(&inner.spilled_peak, &inner.spilled_now);
                Some(x)
            }
            Err(e) => {
                self.fail(bytes, &e);
                None
            }
        }
    }
}

/// Gives `len` bytes of `file` from `offset` on blocks of their own on its file system: a
/// store to a mapped page that the file system cannot back is a signal (SIGBUS), not an
/// error, so a full disk must be met here, as an error, before the file is mapped.
fn reserve(file: &File, offset: u64, len: u64) -> std::io::Result<()> {
    if len == 0 {
        return Ok(());
    }
    #[cfg(target_os = "linux")]
    match rustix::fs::fallocate(file, rustix::fs::FallocateFlags::empty(), offset, len) {
        Ok(()) => return Ok(()),
        // File systems without fallocate: write the zeros (what posix_fallocate does).
        Err(rustix::io::Errno::OPNOTSUPP) => {}
        Err(e) => return Err(e.into()),
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileExt;
        let zeros = vec![0u8; 1 << 20];
        let mut at = offset;
        while at < offset + len {
            let n = (offset + len - at).min(zeros.len() as u64) as usize;
            file.write_all_at(&zeros[..n], at)?;
            at += n as u64;
        }
    }
    #[cfg(not(unix))]
    let _ = (file, offset);
    Ok(())
}

/// Bytes free for an unprivileged user on the file system of `dir`.
fn free_bytes(dir: &Path) -> Option<u64> {
    #[cfg(target_os = "linux")]
    {
        let v = rustix::fs::statvfs(dir).ok()?;
        Some(v.f_bavail.saturating_mul(v.f_frsize))
    }
    #[cfg(not(target_os = "linux"))]
    {
        let _ = dir;
        None
    }
}

fn note_peak(peak: &AtomicU64, now: &AtomicU64) {
    peak.fetch_max(now.load(Ordering::Relaxed), Ordering::Relaxed);
}

fn byte_len<T>(n: usize) -> u64 {
    (n as u64).saturating_mul(std::mem::size_of::<T>() as u64)
}

/// A growable array of plain records on the heap or in a mapped spill file (see the
/// [module docs](self)); it dereferences to a slice.
pub struct Array<T: Pod> {
    data: Data<T>,
    len: usize,
    /// Heap bytes charged to the store for this array.
    charged: u64,
    store: Store,
}

enum Data<T> {
    Heap(Vec<T>),
    /// A large heap array: an anonymous map in huge pages (see [`huge_map`]).
    Anon(memmap2::MmapMut),
    File {
        file: File,
        map: memmap2::MmapMut,
    },
}

/// Heap arrays of at least this many bytes are anonymous maps in huge pages.
const HUGE_ARRAY: u64 = 8 << 20;

/// A zeroed anonymous map of `bytes` bytes that asks for transparent huge pages, when `bytes`
/// is at least [`HUGE_ARRAY`] and the map can be made.
///
/// The large arrays are read and written at random (the rotation system, the sweep's items,
/// the union-finds): in 4 KiB pages nearly every such access misses the TLB, and the first
/// touch of each page is a page fault. With 2 MiB pages the system time of the
/// 20M-triangle Reeb stage fell from 2.2 s to 0.9 s and its CPU time by about a tenth. A
/// fresh map reads as zeros, so zeroed arrays need no pass.
fn huge_map(bytes: u64) -> Option<memmap2::MmapMut> {
    if bytes < HUGE_ARRAY {
        return None;
    }
    let map = memmap2::MmapMut::map_anon(usize::try_from(bytes).ok()?).ok()?;
    #[cfg(target_os = "linux")]
    {
        // Only a hint: without it (or where THP is off) the map works in small pages.
        let _ = map.advise(memmap2::Advice::HugePage);
    }
    Some(map)
}

impl<T: Pod> Array<T> {
    /// Records that fit without growing.
    pub fn capacity(&self) -> usize {
        match &self.data {
            Data::Heap(v) => v.capacity(),
            Data::File { map, .. } | Data::Anon(map) => map.len() / std::mem::size_of::<T>().max(1),
        }
    }

    /// Whether the records live in a spill file.
    pub fn is_spilled(&self) -> bool {
        matches!(self.data, Data::File { .. })
    }

    /// The store the array came from.
    pub fn store(&self) -> &Store {
        &self.store
    }

    /// Makes room for at least `extra` more records (amortized doubling).
    pub fn reserve(&mut self, extra: usize) {
        let need = self.len.saturating_add(extra);
        if need > self.capacity() {
            self.grow(need.max(self.capacity().saturating_mul(2)).max(8));
        }
    }

    fn reserve_exact(&mut self, n: usize) {
        if n > self.capacity() {
            self.grow(n);
        }
    }

    /// Moves the records into storage for `cap` records: a bigger heap vector while the
    /// store's heap share allows, otherwise a (bigger) spill file.
    fn grow(&mut self, cap: usize) {
        let size = std::mem::size_of::<T>();
        if size == 0 {
            return;
        }
        let new_bytes = byte_len::<T>(cap);
        match &mut self.data {
            Data::Heap(v) => {
                if self.store.take_heap(new_bytes) {
                    if let Some(mut map) = huge_map(new_bytes) {
                        map[..v.len() * size].copy_from_slice(bytemuck::cast_slice(v));
                        self.store.give_heap(self.charged);
                        self.charged = new_bytes;
                        self.data = Data::Anon(map);
                        return;
                    }
                    v.reserve_exact(cap - v.len());
                    self.store.give_heap(self.charged);
                    self.charged = new_bytes;
                    return;
                }
                match self.store.spill_file(new_bytes) {
                    Some((file, mut map)) => {
                        map[..v.len() * size].copy_from_slice(bytemuck::cast_slice(v));
                        self.store.give_heap(self.charged);
                        self.charged = 0;
                        self.data = Data::File { file, map };
                    }
                    None => {
                        // No file could be made: stay on the heap (counted as a fallback).
                        self.store.take_heap_unchecked(new_bytes);
                        v.reserve_exact(cap - v.len());
                        self.store.give_heap(self.charged);
                        self.charged = new_bytes;
                    }
                }
            }
            Data::Anon(map) => {
                let used = self.len * size;
                if self.store.take_heap(new_bytes) {
                    if let Some(mut bigger) = huge_map(new_bytes) {
                        bigger[..used].copy_from_slice(&map[..used]);
                        *map = bigger;
                    } else {
                        let mut v: Vec<T> = Vec::with_capacity(cap);
                        v.extend_from_slice(bytemuck::cast_slice(&map[..used]));
                        self.data = Data::Heap(v);
                    }
                    self.store.give_heap(self.charged);
                    self.charged = new_bytes;
                    return;
                }
                let (file, mut spilled) = match self.store.spill_file(new_bytes) {
                    Some(x) => x,
                    None => {
                        // No file could be made: stay on the heap (counted as a fallback).
                        self.store.take_heap_unchecked(new_bytes);
                        let mut v: Vec<T> = Vec::with_capacity(cap);
                        v.extend_from_slice(bytemuck::cast_slice(&map[..used]));
                        self.store.give_heap(self.charged);
                        self.charged = new_bytes;
                        self.data = Data::Heap(v);
                        return;
                    }
                };
                spilled[..used].copy_from_slice(&map[..used]);
                self.store.give_heap(self.charged);
                self.charged = 0;
                self.data = Data::File { file, map: spilled };
            }
            Data::File { file, map } => {
                let old_bytes = map.len() as u64;
                let bytes = new_bytes.max(4096).max(old_bytes);
                let grown = map
                    .flush_async()
                    .and_then(|_| file.set_len(bytes))
                    .and_then(|_| reserve(file, old_bytes, bytes - old_bytes))
                    .and_then(|_| {
                        // SAFETY: as in `Store::spill_file`; the file was only extended, and the
                        // old map is replaced (and so unmapped) right after.
                        unsafe { memmap2::MmapMut::map_mut(&*file) }
                    });
                match grown {
                    Ok(m) => {
                        let inner = &self.store.0;
                        inner
                            .spilled
                            .fetch_add(bytes - old_bytes, Ordering::Relaxed);
                        inner
                            .spilled_now
                            .fetch_add(bytes - old_bytes, Ordering::Relaxed);
                        note_peak(&inner.spilled_peak, &inner.spilled_now);
                        *map = m;
                    }
                    Err(e) => {
                        // Move to the heap for now; the store reports the fault at the next
                        // phase (`Store::check`).
                        self.store.fail(bytes, &e);
                        let mut v: Vec<T> = Vec::with_capacity(cap);
                        v.extend_from_slice(bytemuck::cast_slice(&map[..self.len * size]));
                        self.store.take_heap_unchecked(new_bytes);
                        self.charged = new_bytes;
                        self.release_file();
                        self.data = Data::Heap(v);
                    }
                }
            }
        }
    }

    fn release_file(&mut self) {
        if let Data::File { map, .. } = &self.data {
            let bytes = map.len() as u64;
            self.store.0.spilled_now.fetch_sub(bytes, Ordering::Relaxed);
        }
    }

    /// Appends a record.
    #[inline]
    pub fn push(&mut self, x: T) {
        let size = std::mem::size_of::<T>();
        match &mut self.data {
            Data::Heap(v) if v.len() < v.capacity() => v.push(x),
            Data::File { map, .. } | Data::Anon(map) if (self.len + 1) * size <= map.len() => {
                map[self.len * size..(self.len + 1) * size].copy_from_slice(bytemuck::bytes_of(&x));
            }
            _ => return self.push_growing(x),
        }
        self.len += 1;
    }

    #[cold]
    fn push_growing(&mut self, x: T) {
        self.reserve(1);
        match &mut self.data {
            Data::Heap(v) => v.push(x),
            Data::File { map, .. } | Data::Anon(map) => {
                let size = std::mem::size_of::<T>();
                map[self.len * size..(self.len + 1) * size].copy_from_slice(bytemuck::bytes_of(&x));
            }
        }
        self.len += 1;
    }

    /// Appends the records of `xs`.
    pub fn extend_from_slice(&mut self, xs: &[T]) {
        self.reserve(xs.len());
        match &mut self.data {
            Data::Heap(v) => v.extend_from_slice(xs),
            Data::File { map, .. } | Data::Anon(map) => {
                let size = std::mem::size_of::<T>();
                map[self.len * size..(self.len + xs.len()) * size]
                    .copy_from_slice(bytemuck::cast_slice(xs));
            }
        }
        self.len += xs.len();
    }

    /// Shortens the array to `n` records (no effect when it is not longer).
    pub fn truncate(&mut self, n: usize) {
        if n < self.len {
            if let Data::Heap(v) = &mut self.data {
                v.truncate(n);
            }
            self.len = n;
        }
    }

    /// Removes and returns the last record.
    pub fn pop(&mut self) -> Option<T> {
        let last = self.last().copied()?;
        self.truncate(self.len - 1);
        Some(last)
    }

    /// Removes every record (the storage is kept).
    pub fn clear(&mut self) {
        self.truncate(0);
    }

    /// The storage of this array, reused for `len` records of another type whose values are
    /// whatever bytes were there: for a caller that writes every record before it reads it,
    /// and would otherwise fault in fresh memory (about 0.3 s a GiB) while this array's is
    /// freed. A mapped array of room enough is reused; otherwise the result is a new zeroed
    /// array.
    pub fn recast<U: Pod>(mut self, len: usize) -> Array<U> {
        let bytes = byte_len::<U>(len);
        let store = self.store.clone();
        match std::mem::replace(&mut self.data, Data::Heap(Vec::new())) {
            Data::Anon(map) if map.len() as u64 >= bytes && std::mem::size_of::<U>() > 0 => Array {
                data: Data::Anon(map),
                len,
                charged: std::mem::take(&mut self.charged),
                store,
            },
            Data::File { file, map }
                if map.len() as u64 >= bytes && std::mem::size_of::<U>() > 0 =>
            {
                Array {
                    data: Data::File { file, map },
                    len,
                    charged: std::mem::take(&mut self.charged),
                    store,
                }
            }
            data => {
                self.data = data;
                drop(self);
                store.zeroed(len)
            }
        }
    }

    /// The records as a heap vector (a copy when they are spilled).
    pub fn into_vec(mut self) -> Vec<T> {
        match std::mem::replace(&mut self.data, Data::Heap(Vec::new())) {
            Data::Heap(v) => {
                self.store.give_heap(std::mem::take(&mut self.charged));
                v
            }
            d @ (Data::File { .. } | Data::Anon(_)) => {
                self.data = d;
                self.to_vec()
            }
        }
    }
}

impl Store {
    fn take_heap_unchecked(&self, bytes: u64) {
        self.0.heap_used.fetch_add(bytes, Ordering::Relaxed);
        note_peak(&self.0.heap_peak, &self.0.heap_used);
    }
}

impl<T: Pod> Drop for Array<T> {
    fn drop(&mut self) {
        match &self.data {
            Data::Heap(_) | Data::Anon(_) => self.store.give_heap(self.charged),
            Data::File { .. } => self.release_file(),
        }
    }
}

impl<T: Pod> Deref for Array<T> {
    type Target = [T];
    #[inline]
    fn deref(&self) -> &[T] {
        match &self.data {
            Data::Heap(v) => v,
            Data::File { map, .. } | Data::Anon(map) => {
                bytemuck::cast_slice(&map[..self.len * std::mem::size_of::<T>()])
            }
        }
    }
}

impl<T: Pod> DerefMut for Array<T> {
    #[inline]
    fn deref_mut(&mut self) -> &mut [T] {
        match &mut self.data {
            Data::Heap(v) => v,
            Data::File { map, .. } | Data::Anon(map) => {
                bytemuck::cast_slice_mut(&mut map[..self.len * std::mem::size_of::<T>()])
            }
        }
    }
}

impl<T: Pod> Clone for Array<T> {
    fn clone(&self) -> Self {
        let mut a = self.store.with_capacity(self.len);
        a.extend_from_slice(self);
        a
    }
}

impl<T: Pod + fmt::Debug> fmt::Debug for Array<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_list().entries(self.iter()).finish()
    }
}

impl<T: Pod + PartialEq> PartialEq for Array<T> {
    fn eq(&self, other: &Self) -> bool {
        **self == **other
    }
}

impl<T: Pod + Eq> Eq for Array<T> {}

impl<T: Pod + PartialEq> PartialEq<Vec<T>> for Array<T> {
    fn eq(&self, other: &Vec<T>) -> bool {
        **self == other[..]
    }
}

impl<T: Pod> Default for Array<T> {
    fn default() -> Self {
        Store::in_memory().with_capacity(0)
    }
}

impl<T: Pod> From<Vec<T>> for Array<T> {
    /// A heap array of an in-memory store.
    fn from(v: Vec<T>) -> Self {
        Store::in_memory().from_vec(v)
    }
}

impl<T: Pod> Extend<T> for Array<T> {
    fn extend<I: IntoIterator<Item = T>>(&mut self, it: I) {
        for x in it {
            self.push(x);
        }
    }
}

impl<T: Pod> FromIterator<T> for Array<T> {
    fn from_iter<I: IntoIterator<Item = T>>(it: I) -> Self {
        Store::in_memory().collect(it)
    }
}

impl<'a, T: Pod> IntoIterator for &'a Array<T> {
    type Item = &'a T;
    type IntoIter = std::slice::Iter<'a, T>;
    fn into_iter(self) -> Self::IntoIter {
        self.iter()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recast_reuses_mapped_storage_and_keeps_the_accounts() {
        // Spilled, mapped on the heap share, and a small heap vector.
        for store in [Store::bounded(1 << 10, None).unwrap(), Store::in_memory()] {
            let a: Array<[u32; 3]> = store.filled(1 << 20, [1, 2, 3]);
            let b: Array<u32> = a.recast(3 << 20);
            assert_eq!(b.len(), 3 << 20);
            assert_eq!(&b[..3], &[1, 2, 3]);
            let c: Array<u64> = store.filled(4, 9).recast(6);
            assert_eq!(&c[..], &[0; 6]);
            drop((b, c));
            assert_eq!(store.0.heap_used.load(Ordering::Relaxed), 0);
            assert_eq!(store.0.spilled_now.load(Ordering::Relaxed), 0);
        }
    }

    #[test]
    fn spills_past_the_heap_share_and_reads_back_the_same() {
        let store = Store::bounded(1 << 10, None).unwrap();
        let small: Array<u32> = store.filled(16, 7);
        assert!(!small.is_spilled());
        let mut big: Array<u64> = store.filled(10_000, 3);
        assert!(big.is_spilled());
        assert!(big.iter().all(|&x| x == 3));
        for i in 0..50_000u64 {
            big.push(i);
        }
        assert_eq!(big.len(), 60_000);
        assert_eq!(big[10_000 + 49_999], 49_999);
        big.sort_unstable();
        assert_eq!(big[0], 0);
        let s = store.stats();
        assert!(s.spilled >= 60_000 * 8, "{s:?}");
        assert_eq!(s.fallbacks, 0);
        drop(big);
        assert_eq!(store.0.spilled_now.load(Ordering::Relaxed), 0);
        drop(small);
        assert_eq!(store.0.heap_used.load(Ordering::Relaxed), 0);
    }

    #[test]
    fn heap_arrays_grow_into_files() {
        let store = Store::bounded(4096, None).unwrap();
        let mut a: Array<[u32; 3]> = store.with_capacity(0);
        for i in 0..10_000u32 {
            a.push([i, i + 1, i + 2]);
        }
        assert!(a.is_spilled());
        assert!(a
            .iter()
            .enumerate()
            .all(|(i, t)| t[0] == i as u32 && t[2] == i as u32 + 2));
        let b = a.clone();
        assert_eq!(a, b);
        assert_eq!(a.into_vec().len(), 10_000);
    }

    #[test]
    fn spill_files_have_no_name() {
        let dir = tempfile::tempdir().unwrap();
        let store = Store::bounded(0, Some(dir.path())).unwrap();
        let a: Array<u8> = store.zeroed(100_000);
        assert!(a.is_spilled());
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
        assert!(store.check().is_ok());
        // The default work directory is the system's: no directory of our own to leave.
        let store = Store::bounded(0, None).unwrap();
        assert_eq!(store.work_dir(), Some(std::env::temp_dir().as_path()));
    }

    #[test]
    fn a_missing_work_directory_is_an_options_error() {
        let e = Store::bounded(0, Some(Path::new("/nonexistent/hantun"))).unwrap_err();
        assert!(e.to_string().contains("/nonexistent/hantun"), "{e}");
    }
}
