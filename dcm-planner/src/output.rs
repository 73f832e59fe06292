//! The one rule for writing an output file, shared by the command, the C API and Python:
//! distinct files in existing folders, none of them the plan; symbolic links written through, FIFOs and devices written directly, regular
//! files replaced atomically; and nothing committed until every output is ready.

use std::io::Write;
use std::path::{Path, PathBuf};

/// Symbolic links followed before giving up (Linux's own limit).
const MAX_LINK_HOPS: usize = 40;

/// An output path checked before solving.
#[derive(Debug, Clone)]
pub struct Output {
    /// What it is, for messages (`output`, `summary`, `plot`, `Ipopt log`).
    pub what: &'static str,
    /// The path as the user gave it.
    pub given: PathBuf,
    /// The path after following symbolic links: what is written.
    target: PathBuf,
    /// A FIFO, device or socket: written directly, never renamed over.
    special: bool,
    identity: Identity,
}

/// What makes two paths the same file: the inode where the file exists, else the canonical
/// path of the folder and the name in it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Identity {
    inode: Option<(u64, u64)>,
    path: PathBuf,
}

fn folder_of(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// Follows symbolic links (also dangling ones: the link's target is what gets created).
fn follow_links(path: &Path) -> Result<PathBuf, String> {
    let mut p = path.to_path_buf();
    for _ in 0..MAX_LINK_HOPS {
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let to = std::fs::read_link(&p).map_err(|e| e.to_string())?;
                p = if to.is_absolute() {
                    to
                } else {
                    folder_of(&p).join(to)
                };
            }
            _ => return Ok(p),
        }
    }
    Err("too many levels of symbolic links".into())
}

fn identity(target: &Path) -> Result<Identity, String> {
    #[cfg(unix)]
    use std::os::unix::fs::MetadataExt;
    let name = target
        .file_name()
        .ok_or_else(|| "names no file".to_string())?;
    let folder = folder_of(target);
    let folder = std::fs::canonicalize(folder)
        .map_err(|_| format!("folder {} does not exist", folder.display()))?;
    if !folder.is_dir() {
        return Err(format!("{} is not a folder", folder.display()));
    }
    let inode = std::fs::metadata(target).ok().map(|m| {
        #[cfg(unix)]
        {
            (m.dev(), m.ino())
        }
        #[cfg(not(unix))]
        {
            let _ = m;
            (0, 0)
        }
    });
    Ok(Identity {
        inode: inode.filter(|_| cfg!(unix)),
        path: folder.join(name),
    })
}

impl Identity {
    fn same_file(&self, other: &Identity) -> bool {
        matches!((self.inode, other.inode), (Some(a), Some(b)) if a == b) || self.path == other.path
    }
}

/// The plan's own identity, to refuse an output that would overwrite it.
pub fn plan_identity(plan: &Path) -> Option<(PathBuf, Identity)> {
    let target = follow_links(plan).ok()?;
    identity(&target).ok().map(|id| (plan.to_path_buf(), id))
}

impl Output {
    /// Checks one output path: its folder exists, it is not a folder, links are followed.
    pub fn check(what: &'static str, given: &Path) -> Result<Self, String> {
        let fail = |why: String| format!("{what} {}: {why}", given.display());
        let target = follow_links(given).map_err(fail)?;
        let meta = std::fs::metadata(&target).ok();
        if meta.as_ref().is_some_and(|m| m.is_dir()) {
            return Err(fail("is a folder".into()));
        }
        let special = meta.as_ref().is_some_and(|m| !m.is_file());
        let identity = identity(&target).map_err(fail)?;
        Ok(Self {
            what,
            given: given.to_path_buf(),
            target,
            special,
            identity,
        })
    }

    /// Where Ipopt should write a log meant for this output: the file itself when it is
    /// special (a FIFO, `/dev/stderr`), else a temporary file beside it, committed later.
    pub fn staging_path(&self) -> Result<(PathBuf, Option<tempfile::TempPath>), String> {
        if self.special {
            return Ok((self.target.clone(), None));
        }
        let tmp = tempfile::Builder::new()
            .prefix(".dcm-plan-")
            .suffix(".tmp")
            .tempfile_in(folder_of(&self.target))
            .map_err(|e| format!("{} {}: {e}", self.what, self.given.display()))?
            .into_temp_path();
        Ok((tmp.to_path_buf(), Some(tmp)))
    }
}

/// Refuses two outputs that name one file, or an output that names the plan.
pub fn check_distinct(
    outputs: &[Output],
    plan: Option<&(PathBuf, Identity)>,
) -> Result<(), String> {
    for (i, a) in outputs.iter().enumerate() {
        if let Some((plan_path, plan_id)) = plan
            && a.identity.same_file(plan_id)
        {
            return Err(format!(
                "{} {} is the plan file {}: it would be overwritten; choose another path",
                a.what,
                a.given.display(),
                plan_path.display()
            ));
        }
        for b in &outputs[i + 1..] {
            // Two writes to one device (say /dev/null twice) lose nothing.
            if a.identity.same_file(&b.identity) && !(a.special && b.special) {
                return Err(format!(
                    "{} {} and {} {} are the same file: one would overwrite the other",
                    a.what,
                    a.given.display(),
                    b.what,
                    b.given.display()
                ));
            }
        }
    }
    Ok(())
}

/// One output ready to be put in place.
enum Ready {
    /// A temporary file beside the target, renamed over it on commit.
    Staged(tempfile::NamedTempFile),
    /// A temporary path Ipopt already wrote (its log), renamed over the target on commit.
    Written(tempfile::TempPath),
    /// Bytes for a FIFO or device, written on commit.
    Direct(Vec<u8>),
}

/// Outputs staged for an all-or-nothing commit.
#[derive(Default)]
pub struct Commit {
    ready: Vec<(Output, Ready)>,
}

impl Commit {
    /// Stages `bytes` for `output`: a regular file goes to a flushed temporary file beside
    /// its target now, so that committing is a rename.
    pub fn stage(&mut self, output: &Output, bytes: Vec<u8>) -> Result<(), String> {
        let ready = if output.special {
            Ready::Direct(bytes)
        } else {
            let fail =
                |e: std::io::Error| format!("{} {}: {e}", output.what, output.given.display());
            let mut tmp = tempfile::Builder::new()
                .prefix(".dcm-plan-")
                .suffix(".tmp")
                .tempfile_in(folder_of(&output.target))
                .map_err(fail)?;
            tmp.write_all(&bytes).map_err(fail)?;
            // A temporary file is private (0600); an output keeps the mode of the file it
            // replaces, or is an ordinary one.
            #[cfg(unix)]
            {
                use std::os::unix::fs::PermissionsExt;
                let mode = std::fs::metadata(&output.target)
                    .map(|m| m.permissions().mode() & 0o7777)
                    .unwrap_or(0o644);
                tmp.as_file()
                    .set_permissions(std::fs::Permissions::from_mode(mode))
                    .map_err(fail)?;
            }
            tmp.as_file().sync_all().map_err(fail)?;
            Ready::Staged(tmp)
        };
        self.ready.push((output.clone(), ready));
        Ok(())
    }

    /// Adds a file already written at a temporary path (Ipopt's log) for the commit.
    pub fn adopt(&mut self, output: &Output, written: Option<tempfile::TempPath>) {
        if let Some(path) = written {
            self.ready.push((output.clone(), Ready::Written(path)));
        }
    }

    /// Names of everything staged, for a message that says what was not written.
    pub fn names(&self) -> Vec<String> {
        self.ready
            .iter()
            .map(|(o, _)| format!("{} {}", o.what, o.given.display()))
            .collect()
    }

    /// Puts every output in place: direct writes first (a device or FIFO can refuse bytes:
    /// a full disk, `/dev/full`, a closed reader), then renames, which in one folder cannot
    /// half-happen; so a failed write leaves every file output as it was. On a failure, the
    /// message says which outputs were written and which not.
    pub fn commit(self) -> Result<(), String> {
        let mut ready = self.ready;
        ready.sort_by_key(|(_, r)| !matches!(r, Ready::Direct(_)));
        let mut done: Vec<String> = Vec::new();
        let mut iter = ready.into_iter();
        while let Some((output, r)) = iter.next() {
            let result = match r {
                Ready::Staged(tmp) => tmp.persist(&output.target).map(drop).map_err(|e| e.error),
                Ready::Written(path) => path.persist(&output.target).map_err(|e| e.error),
                Ready::Direct(bytes) => std::fs::OpenOptions::new()
                    .write(true)
                    .open(&output.target)
                    .and_then(|mut f| f.write_all(&bytes).and_then(|()| f.flush())),
            };
            if let Err(e) = result {
                let mut message = format!("{} {}: {e}", output.what, output.given.display());
                let not: Vec<String> =
                    std::iter::once(format!("{} {}", output.what, output.given.display()))
                        .chain(iter.map(|(o, _)| format!("{} {}", o.what, o.given.display())))
                        .collect();
                if !done.is_empty() {
                    message.push_str(&format!("; written: {}", done.join(", ")));
                }
                message.push_str(&format!("; not written: {}", not.join(", ")));
                return Err(message);
            }
            done.push(format!("{} {}", output.what, output.given.display()));
        }
        Ok(())
    }
}

/// Why [`write()`] wrote nothing.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum WriteError {
    /// The path cannot be an output (its folder does not exist, it is a folder, a loop of
    /// links): nothing was touched.
    #[error("{0}")]
    Refused(String),
    /// Writing failed (a full disk, `/dev/full`, a closed reader): a regular file is left as
    /// it was.
    #[error("{0}")]
    Failed(String),
}

/// Writes `bytes` to `path` as one output named `what` (`"output"`, for messages): a
/// symbolic link is written through (it stays a link), a FIFO or device is written directly,
/// a regular file is replaced atomically (a temporary file beside it, then a rename).
pub fn write(what: &'static str, path: &Path, bytes: Vec<u8>) -> Result<(), WriteError> {
    let output = Output::check(what, path).map_err(WriteError::Refused)?;
    let mut commit = Commit::default();
    commit.stage(&output, bytes).map_err(WriteError::Failed)?;
    commit.commit().map_err(WriteError::Failed)
}
