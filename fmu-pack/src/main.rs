//! `fmu-pack`: builds the `ankle` library and packs it into an FMI 2.0
//! Co-Simulation FMU.
//!
//! ```text
//! cargo run -p fmu-pack --release -- [--out PATH] [--profile NAME] [--no-build]
//!                                    [--platforms host|all|LIST]
//! ```
//!
//! Runs `cargo build --release -p ankle-fmu --lib` (`--profile NAME` for
//! another profile; `$CARGO` when set, else `cargo`), then writes
//! `target/fmu/ankle.fmu` (or `--out PATH`) with `modelDescription.xml`,
//! `binaries/linux64/ankle.so` and `documentation/index.html` (the
//! workspace's `README.md` rendered to HTML). `--platforms all` (or a list
//! such as `linux64,win64`) builds and packs each platform of
//! [`platforms::ALL`] instead, with the cross toolchain `scripts/setup`
//! installs for it.

mod pack;
mod platforms;

use std::env;
use std::ffi::OsString;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use pack::{PackError, Result};
use platforms::{Platform, Tools};

const USAGE: &str = "\
usage: fmu-pack [--out PATH] [--profile NAME] [--no-build] [--platforms host|all|LIST]

Builds the ankle-fmu library (cargo build -p ankle-fmu --lib) and writes the
FMI 2.0 Co-Simulation FMU.

options:
  --out PATH       where to write the FMU (default: <target dir>/fmu/ankle.fmu)
  --profile NAME   cargo profile to build the library with (default: release)
  --no-build       do not run cargo; pack the library that is already built
  --platforms P    host (default: Linux x86_64 against this machine's glibc),
                   all, or a comma-separated list of linux64 (glibc 2.17),
                   aarch64-linux (glibc 2.17), win64 (needs scripts/setup with
                   ANKLE_SETUP_CROSS=1)
  -h, --help       print this help
";

struct Args {
    out: Option<PathBuf>,
    profile: String,
    build: bool,
    platforms: Vec<Platform>,
}

fn parse_args(args: impl IntoIterator<Item = OsString>) -> Result<Option<Args>> {
    let mut parsed = Args {
        out: None,
        profile: "release".to_string(),
        build: true,
        platforms: vec![platforms::HOST],
    };
    let mut args = args.into_iter();
    while let Some(arg) = args.next() {
        let arg = arg
            .into_string()
            .map_err(|a| PackError(format!("argument is not UTF-8: {a:?}")))?;
        let (flag, inline) = match arg.split_once('=') {
            Some((f, v)) if f.starts_with("--") => (f.to_string(), Some(v.to_string())),
            _ => (arg.clone(), None),
        };
        let mut value = |name: &str| -> Result<OsString> {
            match inline.clone() {
                Some(v) => Ok(v.into()),
                None => args
                    .next()
                    .ok_or_else(|| PackError(format!("{name} needs a value\n\n{USAGE}"))),
            }
        };
        match flag.as_str() {
            "-h" | "--help" => return Ok(None),
            "--out" | "-o" => parsed.out = Some(PathBuf::from(value("--out")?)),
            "--profile" => {
                let p = value("--profile")?
                    .into_string()
                    .map_err(|p| PackError(format!("--profile is not UTF-8: {p:?}")))?;
                if p.is_empty() {
                    return Err(PackError("--profile must not be empty".into()));
                }
                parsed.profile = p;
            }
            "--no-build" => parsed.build = false,
            "--platforms" => {
                let p = value("--platforms")?
                    .into_string()
                    .map_err(|p| PackError(format!("--platforms is not UTF-8: {p:?}")))?;
                parsed.platforms = platforms::parse(&p)?;
            }
            _ => return Err(PackError(format!("unknown argument {arg:?}\n\n{USAGE}"))),
        }
    }
    Ok(Some(parsed))
}

/// The workspace root: the parent of this crate's manifest directory,
/// whatever the current directory is.
fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("fmu-pack lives in a subdirectory of the workspace")
        .to_path_buf()
}

/// Cargo's target directory: `$CARGO_TARGET_DIR` (relative to the current
/// directory, as cargo reads it) or `<root>/target`.
fn target_dir(root: &Path) -> Result<PathBuf> {
    match env::var_os("CARGO_TARGET_DIR").filter(|v| !v.is_empty()) {
        Some(dir) => {
            let dir = PathBuf::from(dir);
            if dir.is_absolute() {
                Ok(dir)
            } else {
                let cwd = env::current_dir()
                    .map_err(|e| PackError(format!("cannot read the current directory: {e}")))?;
                Ok(cwd.join(dir))
            }
        }
        None => Ok(root.join("target")),
    }
}

/// The directory cargo puts a profile's artifacts in.
fn profile_dir(profile: &str) -> &str {
    match profile {
        "dev" | "test" => "debug",
        "bench" => "release",
        other => other,
    }
}

fn build_library(
    root: &Path,
    target: &Path,
    profile: &str,
    platform: &Platform,
    tools: &Tools,
) -> Result<()> {
    let work_dir = platform.work_dir(root, target);
    fs::create_dir_all(&work_dir)
        .map_err(|e| PackError(format!("cannot create {}: {e}", work_dir.display())))?;
    let mut cmd = platform.command(tools);
    if profile == "release" {
        cmd.arg("--release");
    } else {
        cmd.args(["--profile", profile]);
    }
    cmd.args(["-p", "ankle-fmu", "--lib", "--manifest-path"])
        .arg(root.join("Cargo.toml"))
        .current_dir(&work_dir)
        .env("CARGO_TARGET_DIR", platform.target_dir(target));
    let program = PathBuf::from(cmd.get_program());
    let shown: Vec<String> = cmd
        .get_args()
        .map(|a| a.to_string_lossy().into_owned())
        .collect();
    eprintln!(
        "fmu-pack: [{}] running {} {}",
        platform.folder,
        program.display(),
        shown.join(" ")
    );
    let status = cmd.status().map_err(|e| {
        PackError(format!(
            "cannot run {}: {e} (for the cross builds run scripts/setup with \
             ANKLE_SETUP_CROSS=1; for the host build set CARGO to the cargo binary)",
            program.display()
        ))
    })?;
    if !status.success() {
        return Err(PackError(format!(
            "building the ankle-fmu library for {} failed ({status}); see cargo's messages above",
            platform.folder
        )));
    }
    Ok(())
}

fn run(args: Args) -> Result<PathBuf> {
    if !cfg!(all(target_os = "linux", target_arch = "x86_64")) {
        return Err(PackError(
            "fmu-pack builds on Linux x86_64 only (the cross toolchains are Debian's)".into(),
        ));
    }
    let root = workspace_root();
    let target = target_dir(&root)?;
    let tools = Tools::from_env(&root);
    let mut binaries = Vec::new();
    for platform in &args.platforms {
        if args.build {
            build_library(&root, &target, &args.profile, platform, &tools)?;
        }
        let so = platform.built_library(&target, profile_dir(&args.profile));
        if !so.is_file() {
            return Err(PackError(format!(
                "the library {} does not exist{}",
                so.display(),
                if args.build {
                    " although cargo build succeeded (is the crate-type cdylib?)"
                } else {
                    "; build it first or drop --no-build"
                }
            )));
        }
        binaries.push((platform.entry(), so));
    }
    let xml = root.join("modelDescription.xml");
    if !xml.is_file() {
        return Err(PackError(format!(
            "the model description {} does not exist",
            xml.display()
        )));
    }
    let readme = root.join("README.md");
    let html = match fs::read_to_string(&readme) {
        Ok(md) => pack::render_html(&md),
        Err(e) => {
            eprintln!(
                "fmu-pack: warning: cannot read {} ({e}); the documentation page says so",
                readme.display()
            );
            pack::render_html(
                "# ankle\n\nA muscle-driven human ankle as an FMI 2.0 Co-Simulation FMU.\n\n\
                 (The project's README.md was missing when this FMU was packed.)\n",
            )
        }
    };
    let out = args.out.unwrap_or_else(|| {
        target
            .join("fmu")
            .join(format!("{}.fmu", pack::MODEL_IDENTIFIER))
    });
    pack::pack(&xml, &binaries, &html, &out)?;
    Ok(fs::canonicalize(&out).unwrap_or(out))
}

fn main() -> ExitCode {
    let args = match parse_args(env::args_os().skip(1)) {
        Ok(Some(args)) => args,
        Ok(None) => {
            print!("{USAGE}");
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            eprintln!("fmu-pack: error: {e}");
            return ExitCode::from(2);
        }
    };
    match run(args) {
        Ok(out) => {
            println!("{}", out.display());
            eprintln!("fmu-pack: wrote {}", out.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("fmu-pack: error: {e}");
            ExitCode::FAILURE
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(list: &[&str]) -> Result<Option<Args>> {
        parse_args(list.iter().map(OsString::from))
    }

    #[test]
    fn defaults() {
        let a = args(&[]).unwrap().unwrap();
        assert_eq!(a.profile, "release");
        assert!(a.out.is_none());
        assert!(a.build);
        assert_eq!(a.platforms, [platforms::HOST]);
    }

    #[test]
    fn options() {
        let a = args(&["--out", "x/a.fmu", "--profile=dev", "--no-build"])
            .unwrap()
            .unwrap();
        assert_eq!(a.out.as_deref(), Some(Path::new("x/a.fmu")));
        assert_eq!(a.profile, "dev");
        assert!(!a.build);
        let a = args(&["--platforms", "all"]).unwrap().unwrap();
        assert_eq!(a.platforms.len(), platforms::ALL.len());
        assert!(args(&["--platforms=win64,nope"]).is_err());
        assert!(args(&["--help"]).unwrap().is_none());
        assert!(args(&["--out"]).is_err());
        assert!(args(&["--bogus"]).is_err());
    }

    #[test]
    fn root_is_the_workspace() {
        let root = workspace_root();
        assert!(root.join("Cargo.toml").is_file());
        assert!(root.join("fmu-pack").is_dir());
        assert_eq!(profile_dir("dev"), "debug");
        assert_eq!(profile_dir("release"), "release");
    }
}
