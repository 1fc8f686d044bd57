//! Input and output: reading inputs (files or stdin), writing to stdout without panicking on
//! a closed pipe, logging to stderr, atomic file writes, and the colour decision.

use crate::args::ColorChoice;
use std::cell::RefCell;
use std::fmt;
use std::io::{self, IsTerminal, Read, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};

/// Why a command stopped early. `BrokenPipe` is not a failure: the reader of stdout has gone
/// (`sdlc check … | head`), so there is nobody left to tell anything.
#[derive(Debug)]
pub enum Failure {
    BrokenPipe,
    /// sdlc itself failed (I/O, bad argument): printed as `error: …`, exit status 2.
    Message(String),
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Failure::BrokenPipe => f.write_str("broken pipe"),
            Failure::Message(m) => f.write_str(m),
        }
    }
}

/// What the commands printed while [`capture`] ran them.
#[derive(Debug, Default)]
pub struct Captured {
    pub stdout: Vec<u8>,
    pub stderr: Vec<u8>,
}

thread_local! {
    /// Set while [`capture`] runs: [`print`], [`print_bytes`] and [`eprint`] append here
    /// instead of writing to the streams, and neither stream is a terminal.
    static CAPTURED: RefCell<Option<Captured>> = const { RefCell::new(None) };
}

/// Runs `f` with this thread's stdout and stderr output collected instead of written (the
/// in-process fuzz target `cli_args` and tests use it). Output from other threads is not
/// collected.
pub fn capture<R>(f: impl FnOnce() -> R) -> (R, Captured) {
    let outer = CAPTURED.replace(Some(Captured::default()));
    let r = f();
    let captured = CAPTURED.replace(outer).unwrap_or_default();
    (r, captured)
}

/// Appends to the captured stdout (`err: false`) or stderr; `false` when not capturing.
fn captured(err: bool, bytes: &[u8]) -> bool {
    CAPTURED.with_borrow_mut(|c| {
        let Some(c) = c else { return false };
        let out = if err { &mut c.stderr } else { &mut c.stdout };
        out.extend_from_slice(bytes);
        true
    })
}

fn capturing() -> bool {
    CAPTURED.with_borrow(Option::is_some)
}

/// Set by the binary: the process ends when its one command does.
static EXITS_AFTER_RUN: AtomicBool = AtomicBool::new(false);

/// Called by `main` before running the command line: the process ends when the command
/// does, so a command may leave its last, largest structures to the exit ([`leave_to_exit`])
/// instead of freeing them record by record. In-process callers (the fuzz targets, tests)
/// never call it, so they free everything.
pub fn set_exits_after_run() {
    EXITS_AFTER_RUN.store(true, Ordering::Relaxed);
}

/// Drops `v`, or, in the binary (see [`set_exits_after_run`]), leaves it to the process exit.
pub fn leave_to_exit<T>(v: T) {
    if EXITS_AFTER_RUN.load(Ordering::Relaxed) {
        std::mem::forget(v);
    } else {
        drop(v);
    }
}

/// Writes `text` to stdout in one go. A closed pipe becomes [`Failure::BrokenPipe`].
pub fn print(text: &str) -> Result<(), Failure> {
    print_bytes(text.as_bytes())
}

/// Writes `bytes` to stdout in one go. A closed pipe becomes [`Failure::BrokenPipe`].
pub fn print_bytes(bytes: &[u8]) -> Result<(), Failure> {
    print_with(&mut |w| w.write_all(bytes))
}

/// A producer of output bytes, writing them to what it is given as it makes them.
pub type Body<'a> = &'a mut dyn FnMut(&mut dyn Write) -> io::Result<()>;

/// Writes what `body` produces to stdout through a buffer (or to the captured stdout). A
/// closed pipe becomes [`Failure::BrokenPipe`].
pub fn print_with(body: Body<'_>) -> Result<(), Failure> {
    if capturing() {
        let mut buf = Vec::new();
        body(&mut buf)
            .map_err(|e| Failure::Message(format!("cannot write to standard output: {e}")))?;
        captured(false, &buf);
        return Ok(());
    }
    let mut out = io::BufWriter::with_capacity(1 << 16, io::stdout().lock());
    match body(&mut out).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == io::ErrorKind::BrokenPipe => Err(Failure::BrokenPipe),
        Err(e) => Err(Failure::Message(format!(
            "cannot write to standard output: {e}"
        ))),
    }
}

/// Writes `text` to stderr, ignoring failures (there is nowhere left to report them).
pub fn eprint(text: &str) {
    if captured(true, text.as_bytes()) {
        return;
    }
    let mut err = io::stderr().lock();
    let _ = err.write_all(text.as_bytes());
    let _ = err.flush();
}

/// Writes one line to stderr, ignoring failures.
pub fn eprintln(line: &str) {
    eprint(&format!("{line}\n"));
}

/// Whether to colour output going to a stream that is (or is not) a terminal.
pub fn use_color(choice: ColorChoice, is_terminal: bool) -> bool {
    match choice {
        ColorChoice::Always => true,
        ColorChoice::Never => false,
        ColorChoice::Auto => {
            is_terminal && std::env::var_os("NO_COLOR").is_none_or(|v| v.is_empty())
        }
    }
}

pub fn stdout_is_terminal() -> bool {
    !capturing() && io::stdout().is_terminal()
}

pub fn stderr_is_terminal() -> bool {
    !capturing() && io::stderr().is_terminal()
}

/// An input named on the command line, read whole.
#[derive(Debug)]
pub struct Input {
    /// The name diagnostics show: the path as given, or `<stdin>`.
    pub name: String,
    pub bytes: Vec<u8>,
    /// Where relative mesh and pixmap paths are resolved: the file's directory, or the
    /// current directory for stdin.
    pub base_dir: PathBuf,
    /// Whether the path ends in `.json` (case-insensitive); `false` for stdin.
    pub json_name: bool,
    /// Whether the path ends in `.sdl` or `.dat` (case-insensitive): SDL whatever its first
    /// byte (a stray `{` is an SDL error, not JSON); `false` for stdin.
    pub sdl_name: bool,
    /// The input is larger than the limit; `bytes` is then empty.
    pub too_large: bool,
}

/// Reads at most `max` bytes; `None` when there is more (reading stops at `max + 1` bytes).
/// The largest input sdlc reads is `--max-input-mib` (64 MiB by default: real scenes are
/// kilobytes, IR with inlined meshes a few megabytes); a larger regular file is reported as
/// `SDL0013` from its size without being read, and a larger stream (stdin, a device) after
/// `max + 1` bytes, so the memory used never depends on the input's size beyond the limit.
///
/// `size` is what the input's metadata says it holds (0 when unknown): the buffer starts at
/// that size plus one byte (so a file that grew since is noticed), and the bytes are read
/// straight into it, without copying or growing.
fn read_capped(mut reader: impl Read, max: u64, size: u64) -> io::Result<Option<Vec<u8>>> {
    // `read_to_end` doubles its buffer, so a stream of `max + 1` bytes would allocate `2 max`;
    // here the buffer grows the same way but never beyond `max + 1` bytes.
    let cap = usize::try_from(max.saturating_add(1)).unwrap_or(usize::MAX);
    let first = usize::try_from(size)
        .unwrap_or(usize::MAX)
        .saturating_add(1)
        .min(cap);
    let mut bytes: Vec<u8> = Vec::new();
    bytes.try_reserve_exact(first)?;
    // `take` stops at the reserved capacity, so `read_to_end` never grows the buffer here.
    (&mut reader).take(first as u64).read_to_end(&mut bytes)?;
    if bytes.len() < first {
        return Ok(Some(bytes));
    }
    let mut chunk = vec![0u8; 64 << 10];
    while bytes.len() < cap {
        let want = chunk.len().min(cap - bytes.len());
        let n = match reader.read(&mut chunk[..want]) {
            Ok(0) => break,
            Ok(n) => n,
            Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(e),
        };
        if bytes.capacity() - bytes.len() < n {
            let grown = bytes.capacity().saturating_mul(2).max(bytes.len() + n);
            bytes.try_reserve_exact(grown.min(cap) - bytes.len())?;
        }
        bytes.extend_from_slice(&chunk[..n]);
    }
    Ok((bytes.len() as u64 <= max).then_some(bytes))
}

/// Whether standard input is a regular file (`sdlc check - < scene.sdl`) with more than `max`
/// bytes left to read: then it is refused from its size, like a named file.
#[cfg(unix)]
fn stdin_file_exceeds(max: u64) -> bool {
    use std::io::Seek;
    use std::os::fd::AsFd;
    let Ok(fd) = io::stdin().as_fd().try_clone_to_owned() else {
        return false;
    };
    let mut file = std::fs::File::from(fd);
    match (file.metadata(), file.stream_position()) {
        (Ok(meta), Ok(pos)) => meta.is_file() && meta.len().saturating_sub(pos) > max,
        _ => false,
    }
}

#[cfg(not(unix))]
fn stdin_file_exceeds(_max: u64) -> bool {
    false
}

/// Reads `path`, or stdin for `-`, up to `max` bytes.
pub fn read_input(path: &Path, max: u64) -> Result<Input, Failure> {
    if path.as_os_str() == "-" {
        let bytes = if stdin_file_exceeds(max) {
            None
        } else {
            read_capped(io::stdin().lock(), max, 0).map_err(|e| {
                Failure::Message(format!("cannot read standard input: {}", io_reason(&e)))
            })?
        };
        return Ok(Input {
            name: "<stdin>".to_string(),
            too_large: bytes.is_none(),
            bytes: bytes.unwrap_or_default(),
            base_dir: PathBuf::from("."),
            json_name: false,
            sdl_name: false,
        });
    }
    let name = path.display().to_string();
    let fail = |e: io::Error| Failure::Message(format!("cannot read `{name}`: {}", io_reason(&e)));
    let file = std::fs::File::open(path).map_err(fail)?;
    let meta = file.metadata().map_err(fail)?;
    if meta.is_dir() {
        return Err(Failure::Message(format!(
            "cannot read `{name}`: it is a directory"
        )));
    }
    // A regular file's size is known before reading: one over the limit is refused without
    // reading a byte (a 1 GiB file costs a `stat`, not 64 MiB of reading). Devices, pipes and
    // `/proc` files report no useful size and are read up to the cap.
    let bytes = if meta.is_file() && meta.len() > max {
        None
    } else {
        read_capped(file, max, if meta.is_file() { meta.len() } else { 0 }).map_err(fail)?
    };
    let base_dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let ext = |x: &str| path.extension().is_some_and(|e| e.eq_ignore_ascii_case(x));
    Ok(Input {
        name,
        too_large: bytes.is_none(),
        bytes: bytes.unwrap_or_default(),
        base_dir,
        json_name: ext("json"),
        sdl_name: ext("sdl") || ext("dat"),
    })
}

/// An I/O error as a lowercase reason, without Rust's `(os error 2)` suffix.
pub fn io_reason(e: &io::Error) -> String {
    match e.kind() {
        io::ErrorKind::NotFound => "no such file or directory".to_string(),
        io::ErrorKind::PermissionDenied => "permission denied".to_string(),
        io::ErrorKind::IsADirectory => "it is a directory".to_string(),
        _ => {
            let s = e.to_string();
            let s = match s.find(" (os error") {
                Some(i) => s[..i].to_string(),
                None => s,
            };
            let mut chars = s.chars();
            match chars.next() {
                Some(c) => c.to_lowercase().chain(chars).collect(),
                None => s,
            }
        }
    }
}

/// `cannot write `PATH`: REASON`, the one wording of every output failure.
pub fn cannot_write(path: &Path, reason: &str) -> Failure {
    Failure::Message(format!("cannot write `{}`: {reason}", path.display()))
}

/// Why writing `path` failed with `e`: a missing directory is named as such.
fn write_reason(path: &Path, e: &io::Error) -> String {
    let dir = parent_dir(path);
    if e.kind() == io::ErrorKind::NotFound && !dir.is_dir() {
        format!("no such directory `{}`", dir.display())
    } else {
        io_reason(e)
    }
}

/// The directory a relative or absolute file name is in (`.` for a bare name).
fn parent_dir(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// Fails unless `path` can be written as far as can be told without writing: its directory
/// exists and it is not a directory (checked early, before work whose result would be lost;
/// [`write_output`] reports any other problem the same way).
pub fn check_output_dir(path: &Path) -> Result<(), Failure> {
    if is_stdout(path) {
        return Ok(());
    }
    if path.is_dir() {
        return Err(cannot_write(path, "it is a directory"));
    }
    let target = resolve_symlinks(path).map_err(|e| cannot_write(path, &io_reason(&e)))?;
    let dir = parent_dir(&target);
    if dir.is_dir() {
        Ok(())
    } else {
        Err(cannot_write(
            path,
            &format!("no such directory `{}`", dir.display()),
        ))
    }
}

/// Whether an output path is `-`, standard output.
pub fn is_stdout(path: &Path) -> bool {
    path.as_os_str() == "-"
}

/// Writes `bytes` to `path`, or to stdout when `path` is `-`. The rule (so that `-o` never
/// turns a device, a pipe or a link into a regular file):
/// - an existing file that is not a regular file (a device such as `/dev/null`, a FIFO,
///   `/dev/stdout`) is written through, directly;
/// - a symbolic link is followed, and its target replaced atomically (a temporary file beside
///   the target, then renamed over it), so the link stays a link;
/// - a regular file, or a name that does not exist yet, is replaced atomically.
pub fn write_output(path: &Path, bytes: &[u8]) -> Result<(), Failure> {
    write_output_with(path, Durability::Synced, &mut |w| w.write_all(bytes))
}

/// Whether an atomically replaced file is flushed to disk before the rename.
///
/// Either way the rename is atomic for every reader while the system runs: `path` holds the
/// old bytes or all of the new ones, never part. Only a crash of the whole system (power
/// loss) can tell the two apart: without the flush, some file systems may then show the new
/// name with an empty or partial file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Durability {
    /// `fsync` before the rename, so even a system crash leaves the old file or the new one:
    /// for everything written over a user's own files (`fmt`, `check --fix`) and the small
    /// outputs that are not made again by the same command, where the flush costs nothing
    /// noticeable.
    Synced,
    /// No `fsync` (as compilers write their outputs): for a product that the same command
    /// makes again (`sdlc lower -o`, where flushing 80 MB of JSON to disk was a fifth of the
    /// command's time; the images of `sdlc render -o` and `sdlc assemble -o`, where it was
    /// 2–4 ms of every render). After a system crash a damaged IR file is refused by its
    /// reader (SDL4001), never rendered wrong, and a damaged image is made again by the same
    /// command.
    Regenerable,
}

/// [`write_output`] of what `body` produces, streamed through a buffer (so a large output
/// is never held whole in memory), by the same rule.
pub fn write_output_with(
    path: &Path,
    durability: Durability,
    body: Body<'_>,
) -> Result<(), Failure> {
    if is_stdout(path) {
        return print_with(body);
    }
    match std::fs::metadata(path) {
        Ok(m) if m.is_dir() => Err(cannot_write(path, "it is a directory")),
        Ok(m) if !m.is_file() => write_through(path, body),
        _ => {
            let target = resolve_symlinks(path).map_err(|e| cannot_write(path, &io_reason(&e)))?;
            write_atomic_with(&target, durability, body)
                .map_err(|e| cannot_write(path, &write_reason(&target, &e)))
        }
    }
}

/// Writes into an existing file that is not a regular one (a device, a FIFO), without
/// creating, truncating or renaming anything.
fn write_through(path: &Path, body: Body<'_>) -> Result<(), Failure> {
    let result = std::fs::OpenOptions::new()
        .write(true)
        .open(path)
        .and_then(|f| {
            let mut w = io::BufWriter::with_capacity(1 << 16, f);
            body(&mut w).and_then(|()| w.flush())
        });
    result.map_err(|e| cannot_write(path, &write_reason(path, &e)))
}

/// The path a chain of symbolic links at `path` ends in (which may not exist yet: a
/// dangling link names the file to create); `path` itself when it is not a link.
fn resolve_symlinks(path: &Path) -> io::Result<PathBuf> {
    // Linux's own limit on links followed in one lookup.
    const MAX_LINKS: usize = 40;
    let mut p = path.to_path_buf();
    for _ in 0..MAX_LINKS {
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let link = std::fs::read_link(&p)?;
                p = if link.is_absolute() {
                    link
                } else {
                    parent_dir(&p).join(link)
                };
            }
            _ => return Ok(p),
        }
    }
    Err(io::Error::other("too many levels of symbolic links"))
}

/// Writes `bytes` to `path` whole or not at all: into a new temporary file in the same
/// directory (so the rename cannot cross file systems), flushed to disk, then renamed over
/// `path`. On any failure the temporary file is removed and `path` is left untouched.
#[cfg(test)]
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    write_atomic_with(path, Durability::Synced, &mut |w| w.write_all(bytes))
}

/// [`write_atomic`] of what `body` produces, streamed through a buffer; flushed to disk
/// before the rename only when `durability` asks for it.
pub fn write_atomic_with(path: &Path, durability: Durability, body: Body<'_>) -> io::Result<()> {
    static COUNTER: AtomicU32 = AtomicU32::new(0);
    let dir = parent_dir(path);
    let file_name = path
        .file_name()
        .ok_or_else(|| io::Error::other("not a file name"))?;
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(file_name);
    tmp_name.push(format!(
        ".{}.{}.tmp",
        std::process::id(),
        COUNTER.fetch_add(1, Ordering::Relaxed)
    ));
    let tmp = dir.join(tmp_name);

    let result = (|| -> io::Result<()> {
        let f = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)?;
        let mut w = io::BufWriter::with_capacity(1 << 16, f);
        body(&mut w)?;
        let f = w.into_inner().map_err(io::IntoInnerError::into_error)?;
        if durability == Durability::Synced {
            f.sync_all()?;
        }
        drop(f);
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_write_replaces_whole_file_and_leaves_no_temporary() {
        let dir = std::env::temp_dir().join(format!("sdlc-output-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let path = dir.join("out.txt");
        write_atomic(&path, b"first").expect("write");
        write_atomic(&path, b"second").expect("overwrite");
        assert_eq!(std::fs::read(&path).expect("read"), b"second");
        // Unflushed (`lower -o`): the same replacement, the same clean directory.
        write_atomic_with(&path, Durability::Regenerable, &mut |w| {
            w.write_all(b"third")
        })
        .expect("overwrite unflushed");
        assert_eq!(std::fs::read(&path).expect("read"), b"third");
        let names: Vec<_> = std::fs::read_dir(&dir)
            .expect("list")
            .filter_map(|e| e.ok())
            .map(|e| e.file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("out.txt")]);
        // A directory that does not exist: an error, and nothing is created.
        assert!(write_atomic(&dir.join("missing/x.txt"), b"x").is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn reading_stops_one_byte_past_the_limit() {
        // An endless stream: only `max + 1` bytes are taken from it, and the buffer never
        // grows past them.
        // Whatever size the metadata claimed.
        for size in [0, 10, 100_000, 100_001, u64::MAX] {
            let got = read_capped(io::repeat(b'x'), 100_000, size).expect("read");
            assert!(got.is_none());
            let mut counted = CountingReader(io::repeat(b'x'), 0);
            assert!(
                read_capped(&mut counted, 100_000, size)
                    .expect("read")
                    .is_none()
            );
            assert_eq!(counted.1, 100_001);
        }
        // At the limit exactly: read whole, with no spare capacity beyond `max + 1`.
        let data: Vec<u8> = (0..200_000u32).map(|i| (i % 251) as u8).collect();
        for size in [0, 1, 65_536, 199_999, 200_000, 200_001, u64::MAX] {
            let got = read_capped(&data[..], 200_000, size)
                .expect("read")
                .expect("fits");
            assert_eq!(got, data, "size {size}");
            assert!(got.capacity() <= 200_001, "size {size}");
        }
        assert_eq!(read_capped(&b""[..], 0, 0).expect("read"), Some(Vec::new()));
        assert_eq!(read_capped(&b"a"[..], 0, 0).expect("read"), None);
        assert_eq!(read_capped(&b"a"[..], 0, 1).expect("read"), None);
    }

    #[test]
    fn a_file_of_known_size_is_read_into_one_buffer_of_that_size() {
        let data: Vec<u8> = (0..300_000u32).map(|i| (i % 253) as u8).collect();
        let got = read_capped(&data[..], 1 << 20, 300_000)
            .expect("read")
            .expect("fits");
        assert_eq!(got, data);
        assert_eq!(got.capacity(), 300_001);
        // A file that grew or shrank since its size was taken is still read whole.
        for size in [0, 1000, 299_999, 300_001, 500_000] {
            let got = read_capped(&data[..], 1 << 20, size)
                .expect("read")
                .expect("fits");
            assert_eq!(got, data, "size {size}");
        }
    }

    struct CountingReader<R>(R, u64);

    impl<R: Read> Read for CountingReader<R> {
        fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
            let n = self.0.read(buf)?;
            self.1 += n as u64;
            Ok(n)
        }
    }

    #[test]
    fn a_file_over_the_limit_is_refused_from_its_size() {
        let dir = std::env::temp_dir().join(format!("sdlc-output-size-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let path = dir.join("big.sdl");
        let file = std::fs::File::create(&path).expect("create");
        // Sparse, and over any `usize` buffer a 32-bit reader could allocate.
        file.set_len(1 << 32).expect("set_len");
        drop(file);
        let input = read_input(&path, 64 << 20).expect("read_input");
        assert!(input.too_large);
        assert!(input.bytes.is_empty());
        std::fs::write(&path, b"sphere\n").expect("write");
        let input = read_input(&path, 7).expect("read_input");
        assert!(!input.too_large);
        assert_eq!(input.bytes, b"sphere\n");
        assert!(read_input(&path, 6).expect("read_input").too_large);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn write_errors_have_one_wording() {
        let dir = std::env::temp_dir().join(format!("sdlc-output-wording-{}", std::process::id()));
        let missing = dir.join("x/out.png");
        let Err(Failure::Message(early)) = check_output_dir(&missing) else {
            panic!("a missing directory is an error");
        };
        let Err(Failure::Message(late)) = write_output(&missing, b"x") else {
            panic!("a missing directory is an error");
        };
        assert_eq!(early, late);
        assert_eq!(
            early,
            format!(
                "cannot write `{}`: no such directory `{}`",
                missing.display(),
                dir.join("x").display()
            )
        );
        assert!(!dir.exists());
    }

    #[test]
    fn reasons_are_lowercase_without_os_error() {
        let e = io::Error::from_raw_os_error(2);
        assert_eq!(io_reason(&e), "no such file or directory");
    }
}
