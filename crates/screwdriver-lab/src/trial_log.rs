//! A campaign's record of finished trials, `DIR/trials.jsonl`: one JSON line per trial,
//! written in one `write` with its newline and synced the moment the trial finishes, so a
//! kill at any moment loses at most the trials in flight.
//!
//! A kill can leave only a last line without its newline: whole (the kill came before the
//! newline reached the disk) or cut. Reading keeps a whole one and skips a cut one; a resume
//! ends a whole one with its newline, and takes a cut one out by writing the log without it
//! to a temporary file and renaming that over the log, so the finished trials are on disk
//! throughout.

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

use screwdriver::{write_atomically_then, Result, TaskError};

use crate::trial_record::TrialRecord;

/// The writes to a trial log, in the order they can happen; a test hook runs before each.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum WritePoint {
    /// Appending a finished trial: its JSON and newline in one write, then a sync.
    AppendLine,
    /// A resume ending a whole but unterminated last line with its newline.
    TerminateLine,
    /// A resume writing the log without its cut last line to the temporary file.
    RewriteTemporary,
    /// A resume renaming that temporary file over the log.
    RewriteRename,
}

/// Called before each write; an `Err` stands for a kill at that point (nothing after it is
/// written). Campaigns pass [`no_hook`].
pub(crate) type WriteHook<'a> = &'a (dyn Fn(WritePoint) -> std::io::Result<()> + Sync);

/// The hook of a real campaign: every write goes ahead.
pub(crate) fn no_hook(_: WritePoint) -> std::io::Result<()> {
    Ok(())
}

/// How the log's text ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Tail {
    /// With a newline (or empty).
    Clean,
    /// With a whole trial that lacks its newline.
    Unterminated,
    /// With a cut line, starting at this byte.
    Cut(usize),
}

/// The trials of a log's text, each with its 1-based line number, and how the text ends;
/// `Err` naming the file and line if a line before the last is not a trial.
fn parse(path: &Path, text: &str) -> Result<(Vec<(usize, TrialRecord)>, Tail)> {
    let (mut trials, mut tail, mut start) = (Vec::new(), Tail::Clean, 0);
    for (i, segment) in text.split_inclusive('\n').enumerate() {
        let terminated = segment.ends_with('\n');
        let at = start;
        start += segment.len();
        if segment.trim().is_empty() {
            continue;
        }
        match serde_json::from_str::<TrialRecord>(segment) {
            Ok(t) => {
                trials.push((i + 1, t));
                if !terminated {
                    tail = Tail::Unterminated;
                }
            }
            Err(_) if !terminated => tail = Tail::Cut(at),
            Err(e) => {
                return Err(TaskError::file(
                    path,
                    format!("line {}: not a trial record: {e}", i + 1),
                ))
            }
        }
    }
    Ok((trials, tail))
}

/// The trials sorted by index, each once: a trial recorded twice with the same outcome (the
/// same episodes but for their timings) counts once; with different outcomes it is an `Err`
/// naming both lines.
fn unique(path: &Path, mut lines: Vec<(usize, TrialRecord)>) -> Result<Vec<TrialRecord>> {
    lines.sort_by_key(|(line, t)| (t.trial, *line));
    let mut out: Vec<(usize, TrialRecord)> = Vec::with_capacity(lines.len());
    for (line, t) in lines {
        match out.last() {
            Some((first, kept)) if kept.trial == t.trial => {
                if kept.without_timings() != t.without_timings() {
                    return Err(TaskError::file(
                        path,
                        format!(
                            "lines {first} and {line} both record trial {} with different outcomes (two campaigns wrote to one directory?)",
                            t.trial
                        ),
                    ));
                }
            }
            _ => out.push((line, t)),
        }
    }
    Ok(out.into_iter().map(|(_, t)| t).collect())
}

/// Reads the trials recorded in `path`, sorted by trial index, each once (a trial recorded
/// twice with the same outcome counts once); a last line cut by a kill is skipped (that trial
/// runs again on resume). `Err` naming the file if it cannot be read, if an earlier line is
/// not a trial, or if a trial is recorded twice with different outcomes.
pub fn read_trials(path: &Path) -> Result<Vec<TrialRecord>> {
    let text = std::fs::read_to_string(path).map_err(|e| TaskError::file(path, e))?;
    let (lines, _) = parse(path, &text)?;
    unique(path, lines)
}

/// Reads the log at `path` for a resume and repairs its end so that appends start on a fresh
/// line (see the module doc); every finished trial stays on disk whenever a kill comes.
pub(crate) fn recover(path: &Path, hook: WriteHook<'_>) -> Result<Vec<TrialRecord>> {
    let text = std::fs::read_to_string(path).map_err(|e| TaskError::file(path, e))?;
    let (lines, tail) = parse(path, &text)?;
    let trials = unique(path, lines)?;
    let io = |e: std::io::Error| TaskError::file(path, e);
    match tail {
        Tail::Clean => {}
        Tail::Unterminated => {
            hook(WritePoint::TerminateLine).map_err(io)?;
            let mut file = std::fs::OpenOptions::new()
                .append(true)
                .open(path)
                .map_err(io)?;
            file.write_all(b"\n").map_err(io)?;
            file.sync_data().map_err(io)?;
        }
        Tail::Cut(keep) => {
            hook(WritePoint::RewriteTemporary).map_err(io)?;
            write_atomically_then(path, &text.as_bytes()[..keep], || {
                hook(WritePoint::RewriteRename).map_err(io)
            })?;
        }
    }
    Ok(trials)
}

/// Appends finished trials to a log, one synced write each.
#[derive(Debug)]
pub(crate) struct TrialAppender {
    file: File,
    path: PathBuf,
}

impl TrialAppender {
    /// Opens (creating) the log at `path` for appending.
    pub(crate) fn open(path: &Path) -> Result<Self> {
        let file = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
            .map_err(|e| TaskError::file(path, e))?;
        Ok(Self {
            file,
            path: path.to_path_buf(),
        })
    }

    /// Appends `record` as one line: its JSON and newline in one write, then synced.
    pub(crate) fn append(&mut self, record: &TrialRecord, hook: WriteHook<'_>) -> Result<()> {
        let io = |e: std::io::Error| TaskError::file(&self.path, e);
        let mut line = serde_json::to_string(record).map_err(|e| TaskError::file(&self.path, e))?;
        line.push('\n');
        hook(WritePoint::AppendLine).map_err(io)?;
        self.file.write_all(line.as_bytes()).map_err(io)?;
        self.file.sync_data().map_err(io)
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)]
    use std::sync::atomic::{AtomicUsize, Ordering};

    use super::*;
    use screwdriver::temporary_path;

    fn trial(i: usize) -> TrialRecord {
        TrialRecord {
            trial: i,
            seed: 40 + i as u64,
            noise_seed: 1_000_040 + i as u64,
            episodes: Vec::new(),
            failures: vec![("baseline".into(), format!("failure {i}"))],
        }
    }

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("trial-log-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir.join("trials.jsonl")
    }

    fn line(t: &TrialRecord) -> String {
        serde_json::to_string(t).unwrap()
    }

    /// A hook that kills at the `n`-th write (0-based) and lets the others through.
    fn kill_at(n: usize, count: &AtomicUsize) -> impl Fn(WritePoint) -> std::io::Result<()> + '_ {
        move |_| {
            if count.fetch_add(1, Ordering::SeqCst) == n {
                Err(std::io::Error::other("killed"))
            } else {
                Ok(())
            }
        }
    }

    #[test]
    fn a_kill_anywhere_in_a_line_loses_only_that_trial() {
        let path = scratch("cut");
        let done = format!("{}\n{}\n", line(&trial(0)), line(&trial(1)));
        let last = format!("{}\n", line(&trial(2)));
        // Every byte the kill could stop the last write at, from nothing to all but nothing.
        for cut in 0..=last.len() {
            std::fs::write(&path, format!("{done}{}", &last[..cut])).unwrap();
            let expect: Vec<usize> = if cut + 1 >= last.len() {
                vec![0, 1, 2]
            } else {
                vec![0, 1]
            };
            let read: Vec<usize> = read_trials(&path)
                .unwrap()
                .iter()
                .map(|t| t.trial)
                .collect();
            assert_eq!(read, expect, "read, cut at {cut}");
            let recovered = recover(&path, &no_hook).unwrap();
            assert_eq!(
                recovered.iter().map(|t| t.trial).collect::<Vec<_>>(),
                expect,
                "recover, cut at {cut}"
            );
            let text = std::fs::read_to_string(&path).unwrap();
            assert!(text.is_empty() || text.ends_with('\n'), "cut at {cut}");
            // Appending after the repair gives a log that reads whole.
            TrialAppender::open(&path)
                .unwrap()
                .append(&trial(3), &no_hook)
                .unwrap();
            let mut again = expect.clone();
            again.push(3);
            let read: Vec<usize> = read_trials(&path)
                .unwrap()
                .iter()
                .map(|t| t.trial)
                .collect();
            assert_eq!(read, again, "after the append, cut at {cut}");
        }
    }

    #[test]
    fn a_kill_at_each_write_of_a_resume_keeps_every_finished_trial() {
        let path = scratch("resume");
        let done = format!("{}\n{}", line(&trial(0)), line(&trial(1)));
        // Tails: a whole unterminated trial (terminate) and a cut one (rewrite, two points).
        let cut = format!("{done}\n{}", &line(&trial(2))[..20]);
        for (text, writes) in [(done.clone(), 1), (cut, 2)] {
            for n in 0..writes {
                std::fs::write(&path, &text).unwrap();
                let count = AtomicUsize::new(0);
                assert!(recover(&path, &kill_at(n, &count)).is_err());
                // Whatever the kill left, the next resume finds both finished trials.
                let trials = recover(&path, &no_hook).unwrap();
                assert_eq!(trials, vec![trial(0), trial(1)], "kill at write {n}");
                assert!(std::fs::read_to_string(&path).unwrap().ends_with('\n'));
            }
        }
        // A temporary file left by a killed rewrite is replaced, not read.
        std::fs::write(temporary_path(&path), "garbage").unwrap();
        std::fs::write(&path, format!("{done}\n{{\"trial\"")).unwrap();
        assert_eq!(recover(&path, &no_hook).unwrap().len(), 2);
    }

    #[test]
    fn a_kill_at_each_append_loses_only_the_trial_in_flight() {
        for n in 0..4 {
            let path = scratch("append");
            let count = AtomicUsize::new(0);
            let hook = kill_at(n, &count);
            let mut log = TrialAppender::open(&path).unwrap();
            let written: Vec<usize> = (0..4)
                .take_while(|&i| log.append(&trial(i), &hook).is_ok())
                .collect();
            assert_eq!(written.len(), n);
            let trials = recover(&path, &no_hook).unwrap();
            assert_eq!(trials.iter().map(|t| t.trial).collect::<Vec<_>>(), written);
        }
    }

    #[test]
    fn a_trial_twice_counts_once_and_two_outcomes_are_refused() {
        let path = scratch("twice");
        let t = trial(1);
        std::fs::write(
            &path,
            format!("{}\n{}\n{}\n", line(&t), line(&trial(0)), line(&t)),
        )
        .unwrap();
        let read = read_trials(&path).unwrap();
        assert_eq!(read, vec![trial(0), t.clone()]);
        let mut other = t.clone();
        other.failures[0].1 = "another failure".into();
        std::fs::write(&path, format!("{}\n{}\n", line(&t), line(&other))).unwrap();
        let err = read_trials(&path).unwrap_err().to_string();
        assert!(
            err.contains("lines 1 and 2") && err.contains("trial 1"),
            "{err}"
        );
    }

    #[test]
    fn a_bad_line_before_the_last_is_an_error_naming_it() {
        let path = scratch("bad");
        std::fs::write(&path, format!("{}\nnot json\n", line(&trial(0)))).unwrap();
        let err = read_trials(&path).unwrap_err().to_string();
        assert!(
            err.contains("trials.jsonl") && err.contains("line 2"),
            "{err}"
        );
    }
}
