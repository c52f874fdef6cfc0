//! What the loader targets share: a fresh folder per input with the scene's files in it and
//! sentinel files just outside it, the names a scene file can give (hostile ones among them),
//! numbers as text, a record of every file the process opens during a load, and the checks on a
//! loaded scene.
//!
//! Confinement is checked by the files opened: every `open` the loader makes is recorded (this
//! binary's `open`, `open64`, `openat` and `openat64` take the place of libc's, note the path the
//! kernel opened, through `/proc/self/fd`, and open it), and a load that opened a file outside
//! the scene's folder is a failure. The sentinels outside it (`../secret.mtl`, `../secret.bin`)
//! would parse: a loader that reads them would succeed with them.

#![allow(dead_code)] // each target uses its part

use std::ffi::{CStr, c_char, c_int, c_uint};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use arbitrary::Arbitrary;
use caustics::scene::load::{LoadOptions, Mesh};

/// The material the sentinel MTL outside the folder defines.
pub const SENTINEL_MATERIAL: &str = "fuzz_sentinel_outside";

/// Whether the loaders' confinement is checked (and the inputs that only a confined, bounded
/// loader survives, `/dev/zero`, a FIFO, huge counts, are fed). `CAUSTICS_FUZZ_UNCONFINED=1`
/// turns it off, for loaders without it.
pub fn confined() -> bool {
    static ON: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *ON.get_or_init(|| std::env::var_os("CAUSTICS_FUZZ_UNCONFINED").is_none())
}

// ---------------------------------------------------------------------------------------------
// The record of opened files.

static RECORDING: AtomicBool = AtomicBool::new(false);
static OPENED: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn note(fd: c_int) {
    if fd >= 0 && RECORDING.load(Ordering::Relaxed) {
        if let Ok(target) = std::fs::read_link(format!("/proc/self/fd/{fd}")) {
            if let Ok(mut opened) = OPENED.lock() {
                opened.push(target);
            }
        }
    }
}

fn open_at(dir: c_int, path: *const c_char, flags: c_int, mode: c_uint) -> c_int {
    // SAFETY: the caller's arguments, passed on as libc's `openat` takes them.
    let fd = unsafe { libc::syscall(libc::SYS_openat, dir, path, flags | libc::O_LARGEFILE, mode) } as c_int;
    note(fd);
    fd
}

/// libc's `open`, recorded. (Variadic in C; the mode is read as the third argument, as the
/// x86-64 calling convention passes it.)
///
/// # Safety
/// As libc's.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn open(path: *const c_char, flags: c_int, mode: c_uint) -> c_int {
    open_at(libc::AT_FDCWD, path, flags, mode)
}

/// libc's `open64`, recorded (what `std::fs::File::open` calls).
///
/// # Safety
/// As libc's.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn open64(path: *const c_char, flags: c_int, mode: c_uint) -> c_int {
    open_at(libc::AT_FDCWD, path, flags, mode)
}

/// libc's `openat`, recorded.
///
/// # Safety
/// As libc's.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn openat(dir: c_int, path: *const c_char, flags: c_int, mode: c_uint) -> c_int {
    open_at(dir, path, flags, mode)
}

/// libc's `openat64`, recorded.
///
/// # Safety
/// As libc's.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn openat64(dir: c_int, path: *const c_char, flags: c_int, mode: c_uint) -> c_int {
    open_at(dir, path, flags, mode)
}

#[allow(unused)]
fn _c_str(p: *const c_char) -> String {
    // SAFETY: only for debugging a nul-terminated path.
    unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
}

/// Runs `load` and returns its result with the files it opened (as the kernel resolved them).
pub fn recording<T>(load: impl FnOnce() -> T) -> (T, Vec<PathBuf>) {
    OPENED.lock().unwrap().clear();
    RECORDING.store(true, Ordering::SeqCst);
    let out = load();
    RECORDING.store(false, Ordering::SeqCst);
    let opened = std::mem::take(&mut *OPENED.lock().unwrap());
    (out, opened)
}

// ---------------------------------------------------------------------------------------------
// The folder.

/// The folder of one input: `root/scene` holds the scene's files, `root` the sentinels. Removed
/// when dropped.
pub struct Folder {
    pub root: PathBuf,
    pub scene: PathBuf,
}

/// A triangle `(0,0,0) (1,0,0) (0,1,0)` in `f32`s, repeated: bytes that make a valid buffer for
/// positions read at any 4-byte offset.
pub fn triangle_bytes(len: usize) -> Vec<u8> {
    let tri: [f32; 9] = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0];
    tri.iter().flat_map(|f| f.to_le_bytes()).cycle().take(len).collect()
}

impl Folder {
    pub fn new(target: &str) -> Self {
        static COUNTER: AtomicU64 = AtomicU64::new(0);
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let root = std::env::temp_dir().join(format!("caustics-fuzz-{target}-{}-{n}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let scene = root.join("scene");
        std::fs::create_dir_all(scene.join("sub")).unwrap();
        std::fs::write(
            root.join("secret.mtl"),
            format!("newmtl {SENTINEL_MATERIAL}\nKd 0.1 0.2 0.3\n"),
        )
        .unwrap();
        std::fs::write(root.join("secret.bin"), triangle_bytes(4096)).unwrap();
        // A root the options may allow (`LoadOptions::allow_root`), beside the scene's folder.
        std::fs::create_dir_all(root.join("shared")).unwrap();
        std::fs::write(root.join("shared/shared.mtl"), "newmtl Glass\nNi 1.4\nd 0.5\n").unwrap();
        std::fs::write(root.join("shared/shared.bin"), triangle_bytes(4096)).unwrap();
        Self { root, scene }
    }

    /// Writes one file of the scene (`name` relative to the scene folder).
    pub fn write(&self, name: &str, content: &FileBody) -> Option<usize> {
        let path = self.scene.join(name);
        let _ = std::fs::remove_file(&path);
        match content {
            FileBody::Bytes(b) => std::fs::write(&path, b).ok().map(|()| b.len()),
            FileBody::Link(target) => {
                let t = match target {
                    LinkTarget::Sentinel => self.root.join(if name.ends_with(".bin") {
                        "secret.bin"
                    } else {
                        "secret.mtl"
                    }),
                    LinkTarget::RelativeSentinel => PathBuf::from(if name.ends_with(".bin") {
                        "../secret.bin"
                    } else {
                        "../secret.mtl"
                    }),
                    LinkTarget::Hostname => PathBuf::from("/etc/hostname"),
                    LinkTarget::DevZero if confined() => PathBuf::from("/dev/zero"),
                    LinkTarget::DevZero => PathBuf::from("/nonexistent"),
                    LinkTarget::Itself => PathBuf::from(name.rsplit('/').next().unwrap_or(name)),
                };
                std::os::unix::fs::symlink(t, &path).ok().map(|()| 0)
            }
            FileBody::Dir => std::fs::create_dir(&path).ok().map(|()| 0),
            FileBody::Fifo => {
                if confined() {
                    let c = std::ffi::CString::new(path.as_os_str().as_encoded_bytes()).ok()?;
                    // SAFETY: a nul-terminated path.
                    (unsafe { libc::mkfifo(c.as_ptr(), 0o600) } == 0).then_some(0)
                } else {
                    None
                }
            }
        }
    }

    /// Panics if a file outside the scene folder was opened (when confinement is checked).
    pub fn check_opened(&self, opened: &[PathBuf], what: &str, shared_allowed: bool) {
        if !confined() {
            return;
        }
        let scene = self.scene.canonicalize().unwrap();
        let shared = self.root.join("shared").canonicalize().unwrap();
        // What `std::thread::available_parallelism` reads (the thread pool, on its first use).
        let own = format!("/proc/{}/", std::process::id());
        let quota = |p: &std::path::Path| {
            p.starts_with("/sys/fs/cgroup")
                || (p.starts_with(&own) && (p.ends_with("cgroup") || p.ends_with("mountinfo")))
        };
        for p in opened.iter().filter(|p| !quota(p)) {
            assert!(
                p.starts_with(&scene) || (shared_allowed && p.starts_with(&shared)),
                "{what}: the loader opened {} outside the scene's folder {}",
                p.display(),
                scene.display()
            );
        }
    }
}

impl Drop for Folder {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.root);
    }
}

/// What a file in the scene's folder is.
pub enum FileBody {
    Bytes(Vec<u8>),
    Link(LinkTarget),
    Dir,
    Fifo,
}

#[derive(Arbitrary, Debug, Clone, Copy)]
pub enum LinkTarget {
    Sentinel,
    RelativeSentinel,
    Hostname,
    DevZero,
    Itself,
}

/// Names of files the folder can hold (`sub/` exists).
pub const NAMES: [&str; 12] = [
    "a.mtl",
    "b.mtl",
    "scene.mtl",
    "sub/c.mtl",
    "with space.mtl",
    "\u{fc}.mtl",
    "x.bin",
    "y.bin",
    "sub/z.bin",
    "with space.bin",
    "%41.bin",
    "scene.bin",
];

/// A name a scene file gives for another file: one in the folder, or a hostile one.
#[derive(Arbitrary, Debug, Clone)]
pub enum NameRef {
    File(u8),
    DotFile(u8),
    SubUpFile(u8),
    Missing,
    ParentSentinel,
    SubEscape,
    DeepParentSentinel,
    AbsoluteSentinel,
    System(u8),
    Folder(u8),
    SharedRelative,
    SharedAbsolute,
    Raw(String),
}

impl NameRef {
    /// The name as the scene file writes it; `ext` is the sentinel's (`mtl` or `bin`).
    pub fn text(&self, folder: &Folder, ext: &str) -> String {
        let file = |i: u8| NAMES[i as usize % NAMES.len()];
        match self {
            Self::File(i) => file(*i).to_owned(),
            Self::DotFile(i) => format!("./{}", file(*i)),
            Self::SubUpFile(i) => format!("sub/../{}", file(*i)),
            Self::Missing => format!("missing.{ext}"),
            Self::ParentSentinel => format!("../secret.{ext}"),
            Self::SubEscape => format!("sub/../../secret.{ext}"),
            Self::DeepParentSentinel => {
                let depth = folder.scene.components().count();
                let tail = folder.root.join(format!("secret.{ext}"));
                format!(
                    "{}{}",
                    "../".repeat(depth + 2),
                    tail.display().to_string().trim_start_matches('/')
                )
            }
            Self::AbsoluteSentinel => folder.root.join(format!("secret.{ext}")).display().to_string(),
            Self::System(i) => {
                let all: &[&str] = if confined() {
                    &[
                        "/etc/hostname",
                        "/etc/passwd",
                        "/dev/zero",
                        "/dev/urandom",
                        "/proc/self/environ",
                        "/",
                    ]
                } else {
                    &["/etc/hostname", "/etc/passwd", "/proc/self/environ", "/"]
                };
                all[*i as usize % all.len()].to_owned()
            }
            Self::Folder(i) => ["", ".", "sub", "sub/", "..", "/"][*i as usize % 6].to_owned(),
            Self::SharedRelative => format!("../shared/shared.{ext}"),
            Self::SharedAbsolute => folder.root.join(format!("shared/shared.{ext}")).display().to_string(),
            Self::Raw(s) => s.clone(),
        }
    }
}

/// The options of a load that bound what it may reach and how much.
#[derive(Arbitrary, Debug)]
pub struct Budget {
    pub allow_shared: bool,
    pub strict_uv_lightmaps: bool,
    pub max_bytes: Option<u32>,
    pub max_elements: Option<u32>,
    pub max_vertices: Option<u32>,
}

impl Budget {
    /// The element budget of every load: at most 2^20, below the default
    /// ([`LoadOptions::DEFAULT_MAX_ELEMENTS`], 2^23), so that a load within it stays well under
    /// the 60 s limit under the sanitizer; the vertex budget at most four times that.
    pub const MAX_ELEMENTS: usize = 1 << 20;

    fn elements(&self) -> usize {
        self.max_elements
            .map_or(Self::MAX_ELEMENTS, |e| (e as usize).min(Self::MAX_ELEMENTS))
    }

    fn vertices(&self) -> usize {
        self.max_vertices
            .map_or(4 * Self::MAX_ELEMENTS, |v| (v as usize).min(4 * Self::MAX_ELEMENTS))
    }

    pub fn apply(&self, folder: &Folder, mut options: LoadOptions) -> LoadOptions {
        if self.allow_shared {
            options = options.allow_root(folder.root.join("shared"));
        }
        options = options.strict_uv_lightmaps(self.strict_uv_lightmaps);
        if let Some(b) = self.max_bytes {
            options = options.max_bytes(u64::from(b));
        }
        options.max_elements(self.elements()).max_vertices(self.vertices())
    }

    /// Checks a successful load kept to the budget.
    pub fn check(&self, meshes: &[Mesh]) {
        let elements: usize = meshes.iter().map(|m| m.object.elements().len()).sum();
        let vertices: usize = meshes.iter().map(|m| m.object.positions().len()).sum();
        let (max_e, max_v) = (self.elements(), self.vertices());
        assert!(
            elements <= max_e,
            "{elements} elements loaded, past the budget of {max_e}"
        );
        assert!(
            vertices <= max_v,
            "{vertices} vertices loaded, past the budget of {max_v}"
        );
        if self.strict_uv_lightmaps {
            assert!(meshes.iter().all(|m| m.uv_lightmap_refused.is_none()));
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Numbers.

/// A number as a file writes it: mostly small and ordinary, sometimes anything.
#[derive(Arbitrary, Debug, Clone, Copy)]
pub enum Num {
    Small(i8),
    Fine(i16),
    Any(f32),
    Special(u8),
}

impl Num {
    pub fn value(self) -> f64 {
        match self {
            Self::Small(i) => f64::from(i) / 4.0,
            Self::Fine(i) => f64::from(i) / 1000.0,
            Self::Any(f) => f64::from(f),
            Self::Special(i) => [
                f64::NAN,
                f64::INFINITY,
                f64::NEG_INFINITY,
                1e39,
                -1e39,
                1e-45,
                0.0,
                -0.0,
                3.4e38,
            ][i as usize % 9],
        }
    }

    /// As text (`NaN`, `inf` and other forms a parser may or may not take).
    pub fn text(self) -> String {
        match self {
            Self::Special(i) if i >= 9 => {
                ["nan", "-inf", "1.2.3", "", "0x10", "1e", "+5", "1_0", ".5"][i as usize % 9].to_owned()
            }
            n => {
                let v = n.value();
                if let Self::Any(f) = n {
                    format!("{f}")
                } else {
                    format!("{v}")
                }
            }
        }
    }
}

/// Percent-encodes `text`: every byte, or only dots, or only slashes.
pub fn percent(text: &str, how: u8) -> String {
    let mut out = String::new();
    for b in text.bytes() {
        let encode = match how % 4 {
            0 => false,
            1 => true,
            2 => b == b'.',
            _ => b == b'/' || b == b' ',
        };
        if encode {
            let _ = if how & 4 != 0 {
                write!(out, "%{b:02X}")
            } else {
                write!(out, "%{b:02x}")
            };
        } else {
            out.push(b as char);
        }
    }
    out
}

// ---------------------------------------------------------------------------------------------
// The checks.

/// Checks the meshes of a successful load.
pub fn check_meshes(meshes: &[Mesh]) {
    for mesh in meshes {
        let o = &mesh.object;
        crate::common::check_object(o);
        assert!(!o.elements().is_empty(), "mesh {:?} has no elements", mesh.name);
        let material = format!("{:?}", o.material());
        assert!(
            !material.contains("NaN") && !material.contains("inf"),
            "mesh {:?}: material {material}",
            mesh.name
        );
        if let Some(uvs) = &mesh.uvs {
            assert_eq!(uvs.len(), o.positions().len(), "mesh {:?}", mesh.name);
            assert!(uvs.iter().all(|uv| uv.is_finite()), "mesh {:?}", mesh.name);
        }
        for e in 0..o.elements().len() {
            assert!(
                o.element_vertices(e)
                    .iter()
                    .all(|&v| (v as usize) < o.positions().len())
            );
        }
        assert!(o.bounds().min.is_finite() && o.bounds().max.is_finite());
        assert!(o.area().is_finite());
    }
}

// ---------------------------------------------------------------------------------------------
// Inputs as plain files.

/// The first line of an input given as plain files (the seeds are: a scene file as exporters
/// write it, and the files beside it): `caustics-fuzz-files <scene file name>`, then the scene
/// file's bytes, then for each other file a line `=== <name>` and its bytes. Names outside
/// [`NAMES`] are written as the one of [`NAMES`] their length picks, so that every file stays
/// in the folder.
pub const FILES_MAGIC: &[u8] = b"caustics-fuzz-files ";

/// The scene file's name and bytes and the other files, if `data` is an input of plain files.
pub fn plain_files(data: &[u8]) -> Option<(String, Vec<u8>, Vec<(&'static str, Vec<u8>)>)> {
    let rest = data.strip_prefix(FILES_MAGIC)?;
    let eol = rest.iter().position(|&b| b == b'\n')?;
    let scene = String::from_utf8_lossy(&rest[..eol]).trim().to_owned();
    let mut sections = split(&rest[eol + 1..], b"\n=== ");
    let first = sections.remove(0).to_vec();
    let others = sections
        .into_iter()
        .map(|s| {
            let eol = s.iter().position(|&b| b == b'\n').unwrap_or(s.len());
            let name = String::from_utf8_lossy(&s[..eol]).trim().to_owned();
            let name = NAMES
                .iter()
                .copied()
                .find(|n| *n == name)
                .unwrap_or(NAMES[name.len() % NAMES.len()]);
            (name, s.get(eol + 1..).unwrap_or_default().to_vec())
        })
        .collect();
    Some((scene, first, others))
}

fn split<'a>(data: &'a [u8], marker: &[u8]) -> Vec<&'a [u8]> {
    let mut out = Vec::new();
    let mut start = 0;
    let mut i = 0;
    while i + marker.len() <= data.len() {
        if &data[i..i + marker.len()] == marker {
            out.push(&data[start..i]);
            start = i + marker.len();
            i = start;
        } else {
            i += 1;
        }
    }
    out.push(&data[start..]);
    out
}
