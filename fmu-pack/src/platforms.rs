//! The platforms `fmu-pack` can build the library for: the folder each goes
//! to under `binaries/`, and the cargo command that builds it.
//!
//! `host` is what `cargo build` makes here (Linux x86_64, against this
//! machine's glibc). The others are cross builds with the toolchain
//! `scripts/setup` installs when `ANKLE_SETUP_CROSS=1` (README, "Platforms"):
//!
//! - `linux64`: rustup's cargo through `cargo-zigbuild`, linked by zig
//!   against glibc 2.17 (manylinux2014's baseline), so it loads on old
//!   distributions;
//! - `aarch64-linux`: the same against glibc 2.17, with Debian's `cargo-web`
//!   and `-Zbuild-std` (rustup cannot add targets here). The folder is the
//!   FMI 3.0 platform tuple: FMI 2.0's `linux64` means x86_64;
//! - `win64`: Debian's cargo with `-Zbuild-std`, linked by MinGW-w64's gcc,
//!   for `x86_64-win7-windows-gnu`, whose std imports only DLLs that every
//!   Windows since 7 ships (the `x86_64-pc-windows-gnu` std imports
//!   `bcryptprimitives.dll`, Windows 10's, which Debian's wine 8.0 lacks).

use std::env;
use std::path::{Path, PathBuf};
use std::process::Command;

use crate::pack::{PackError, Result, MODEL_IDENTIFIER};

/// How a platform's library is built.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Recipe {
    /// `cargo build` for the host, as before this module existed.
    Host,
    /// `cargo-zigbuild` for `<triple>.<glibc>`; `build_std` with Debian's cargo.
    Zig {
        glibc: &'static str,
        build_std: bool,
    },
    /// Debian's cargo with `-Zbuild-std`, linked by a gcc cross compiler.
    BuildStd { linker: &'static str },
}

/// One entry of `binaries/` and how to make it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Platform {
    /// The folder under `binaries/`.
    pub folder: &'static str,
    /// The Rust target triple (without a glibc suffix).
    pub triple: &'static str,
    /// The library's name inside the folder: `<modelIdentifier>.<ext>`.
    pub ext: &'static str,
    pub recipe: Recipe,
}

/// The host build (Linux x86_64, this machine's glibc).
pub const HOST: Platform = Platform {
    folder: "linux64",
    triple: "x86_64-unknown-linux-gnu",
    ext: "so",
    recipe: Recipe::Host,
};

/// Every platform of the multi-platform FMU, in the order they are packed.
pub const ALL: [Platform; 3] = [
    Platform {
        folder: "linux64",
        triple: "x86_64-unknown-linux-gnu",
        ext: "so",
        recipe: Recipe::Zig {
            glibc: "2.17",
            build_std: false,
        },
    },
    Platform {
        folder: "aarch64-linux",
        triple: "aarch64-unknown-linux-gnu",
        ext: "so",
        recipe: Recipe::Zig {
            glibc: "2.17",
            build_std: true,
        },
    },
    Platform {
        folder: "win64",
        triple: "x86_64-win7-windows-gnu",
        ext: "dll",
        recipe: Recipe::BuildStd {
            linker: "x86_64-w64-mingw32-gcc",
        },
    },
];

/// Parses `--platforms`: `host`, `all`, or a comma-separated list of
/// folders (`linux64,win64,aarch64-linux`), without repeats.
pub fn parse(spec: &str) -> Result<Vec<Platform>> {
    match spec {
        "host" => return Ok(vec![HOST]),
        "all" => return Ok(ALL.to_vec()),
        _ => {}
    }
    let mut chosen: Vec<Platform> = Vec::new();
    for name in spec.split(',').map(str::trim) {
        let p = ALL.iter().find(|p| p.folder == name).ok_or_else(|| {
            let known: Vec<&str> = ALL.iter().map(|p| p.folder).collect();
            PackError(format!(
                "unknown platform {name:?}: use host, all, or a list of {}",
                known.join(", ")
            ))
        })?;
        if chosen.contains(p) {
            return Err(PackError(format!("platform {name:?} named twice")));
        }
        chosen.push(*p);
    }
    Ok(chosen)
}

impl Platform {
    /// The entry in the archive, e.g. `binaries/win64/ankle.dll`.
    pub fn entry(&self) -> String {
        format!("binaries/{}/{MODEL_IDENTIFIER}.{}", self.folder, self.ext)
    }

    /// Cargo's target directory for this build: cross builds use Debian's
    /// rustc, whose artifacts are kept apart from rustup's.
    pub fn target_dir(&self, target: &Path) -> PathBuf {
        match self.recipe {
            Recipe::Host
            | Recipe::Zig {
                build_std: false, ..
            } => target.to_path_buf(),
            _ => target.join("cross"),
        }
    }

    /// The directory to run the build in. zig names its own header
    /// directories relative to the current directory when they lie below
    /// it (as `.venv` lies below the workspace, or below /tmp when the
    /// workspace does), and those relative names then fail in fmi-sys's
    /// build script, which runs elsewhere. zig builds therefore run in
    /// `<target>/zig-cwd`, below which nothing of zig's lies (the manifest
    /// path is absolute).
    pub fn work_dir(&self, root: &Path, target: &Path) -> PathBuf {
        match self.recipe {
            Recipe::Zig { .. } => target.join("zig-cwd"),
            _ => root.to_path_buf(),
        }
    }

    /// Where cargo puts the library of `profile_dir` (`release`, `debug`, ...).
    pub fn built_library(&self, target: &Path, profile_dir: &str) -> PathBuf {
        let dir = self.target_dir(target);
        let dir = match self.recipe {
            Recipe::Host => dir.join(profile_dir),
            _ => dir.join(self.triple).join(profile_dir),
        };
        let prefix = if self.ext == "dll" { "" } else { "lib" };
        dir.join(format!("{prefix}{MODEL_IDENTIFIER}.{}", self.ext))
    }

    /// The cargo invocation that builds this platform's library (the caller
    /// adds the profile, package and manifest arguments).
    pub fn command(&self, tools: &Tools) -> Command {
        let mut cmd;
        match self.recipe {
            Recipe::Host => {
                cmd = Command::new(&tools.cargo);
                cmd.arg("build");
            }
            Recipe::Zig { glibc, build_std } => {
                cmd = Command::new(&tools.zigbuild);
                cmd.arg("zigbuild")
                    .arg("--target")
                    .arg(format!("{}.{glibc}", self.triple));
                // cargo-zigbuild finds zig as `python3 -m ziglang` (the venv's
                // python3, beside it) and runs the `cargo` first on PATH
                // (Debian's, for -Zbuild-std).
                let mut dirs: Vec<&Path> = tools.zigbuild.parent().into_iter().collect();
                if build_std {
                    tools.debian_cargo(&mut cmd);
                    dirs.extend(tools.cross_cargo.parent());
                }
                prepend_path(&mut cmd, &dirs);
            }
            Recipe::BuildStd { linker } => {
                cmd = Command::new(&tools.cross_cargo);
                cmd.args(["build", "--target", self.triple]);
                tools.debian_cargo(&mut cmd);
                let var = self.triple.to_uppercase().replace('-', "_");
                cmd.env(format!("CARGO_TARGET_{var}_LINKER"), linker);
            }
        }
        if !matches!(self.recipe, Recipe::Host) {
            // bindgen (fmi-sys) parses the headers for the target with
            // libclang, which needs clang's own headers (mm_malloc.h on
            // Windows) from its resource directory.
            if let Some(dir) = &tools.clang_resource_dir {
                let var = self.triple.replace('-', "_");
                cmd.env(
                    format!("BINDGEN_EXTRA_CLANG_ARGS_{var}"),
                    format!("-resource-dir={}", dir.display()),
                );
            }
        }
        cmd
    }
}

/// The programs the cross builds run. Each can be overridden by an
/// environment variable; the defaults are where Debian's packages and the
/// project's venv put them.
#[derive(Clone, Debug)]
pub struct Tools {
    /// `$CARGO` or `cargo` (rustup's): the host build.
    pub cargo: PathBuf,
    /// `$ANKLE_CROSS_CARGO` or `/usr/bin/cargo` (Debian's cargo-web).
    pub cross_cargo: PathBuf,
    /// `$ANKLE_CROSS_RUSTC` or `/usr/bin/rustc` (Debian's rustc-web, with
    /// the std sources of rust-web-src).
    pub cross_rustc: PathBuf,
    /// `$CARGO_ZIGBUILD` or `<root>/.venv/bin/cargo-zigbuild`.
    pub zigbuild: PathBuf,
    /// `$ANKLE_CLANG_RESOURCE_DIR`, or the newest
    /// `/usr/lib/llvm-*/lib/clang/*` holding `include/mm_malloc.h`.
    pub clang_resource_dir: Option<PathBuf>,
}

impl Tools {
    pub fn from_env(root: &Path) -> Tools {
        let var = |name: &str, default: PathBuf| -> PathBuf {
            env::var_os(name)
                .filter(|v| !v.is_empty())
                .map(PathBuf::from)
                .unwrap_or(default)
        };
        Tools {
            cargo: var("CARGO", "cargo".into()),
            cross_cargo: var("ANKLE_CROSS_CARGO", "/usr/bin/cargo".into()),
            cross_rustc: var("ANKLE_CROSS_RUSTC", "/usr/bin/rustc".into()),
            zigbuild: var("CARGO_ZIGBUILD", root.join(".venv/bin/cargo-zigbuild")),
            clang_resource_dir: env::var_os("ANKLE_CLANG_RESOURCE_DIR")
                .map(PathBuf::from)
                .or_else(|| newest_resource_dir(Path::new("/usr/lib"))),
        }
    }

    /// Makes `cmd` build with Debian's cargo and rustc and the std sources
    /// (`-Zbuild-std`, allowed on a stable rustc by RUSTC_BOOTSTRAP=1).
    fn debian_cargo(&self, cmd: &mut Command) {
        cmd.args(["-Zbuild-std=std,panic_unwind"])
            .env("RUSTC_BOOTSTRAP", "1")
            .env("CARGO", &self.cross_cargo)
            .env("RUSTC", &self.cross_rustc);
    }
}

/// Puts `dirs` in front of `$PATH` for `cmd`.
fn prepend_path(cmd: &mut Command, dirs: &[&Path]) {
    let path = env::var_os("PATH").unwrap_or_default();
    let all = dirs
        .iter()
        .map(|d| d.to_path_buf())
        .chain(env::split_paths(&path));
    if let Ok(joined) = env::join_paths(all) {
        cmd.env("PATH", joined);
    }
}

/// The resource directory of the newest clang under `<lib>/llvm-*/lib/clang/`.
fn newest_resource_dir(lib: &Path) -> Option<PathBuf> {
    let mut found: Vec<(Vec<u32>, PathBuf)> = Vec::new();
    for llvm in std::fs::read_dir(lib).ok()?.flatten() {
        if !llvm.file_name().to_string_lossy().starts_with("llvm-") {
            continue;
        }
        let clang = llvm.path().join("lib").join("clang");
        for v in std::fs::read_dir(&clang).into_iter().flatten().flatten() {
            let dir = v.path();
            if dir.join("include").join("mm_malloc.h").is_file() {
                let name = v.file_name().to_string_lossy().into_owned();
                let key = name.split('.').map(|p| p.parse().unwrap_or(0)).collect();
                found.push((key, dir));
            }
        }
    }
    found.into_iter().max().map(|(_, dir)| dir)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn host_all_and_lists() {
        assert_eq!(parse("host").unwrap(), vec![HOST]);
        assert_eq!(parse("all").unwrap(), ALL.to_vec());
        let two = parse("win64, aarch64-linux").unwrap();
        assert_eq!(
            two.iter().map(|p| p.folder).collect::<Vec<_>>(),
            ["win64", "aarch64-linux"]
        );
        assert!(parse("win64,win64").is_err());
        let err = parse("darwin64").unwrap_err();
        assert!(
            err.0.contains("darwin64") && err.0.contains("win64"),
            "{err}"
        );
    }

    #[test]
    fn entries_and_built_files() {
        let t = Path::new("/t");
        assert_eq!(HOST.entry(), "binaries/linux64/ankle.so");
        assert_eq!(
            HOST.built_library(t, "release"),
            Path::new("/t/release/libankle.so")
        );
        let [linux, arm, win] = ALL;
        assert_eq!(
            linux.built_library(t, "release"),
            Path::new("/t/x86_64-unknown-linux-gnu/release/libankle.so")
        );
        assert_eq!(arm.entry(), "binaries/aarch64-linux/ankle.so");
        assert_eq!(
            arm.built_library(t, "release"),
            Path::new("/t/cross/aarch64-unknown-linux-gnu/release/libankle.so")
        );
        assert_eq!(win.entry(), "binaries/win64/ankle.dll");
        assert_eq!(
            win.built_library(t, "release"),
            Path::new("/t/cross/x86_64-win7-windows-gnu/release/ankle.dll")
        );
    }

    #[test]
    fn commands_name_the_target_and_the_toolchain() {
        let tools = Tools {
            cargo: "cargo".into(),
            cross_cargo: "/usr/bin/cargo".into(),
            cross_rustc: "/usr/bin/rustc".into(),
            zigbuild: "/v/cargo-zigbuild".into(),
            clang_resource_dir: Some("/clang/14".into()),
        };
        let args = |c: &Command| -> Vec<String> {
            c.get_args().map(|a| a.to_string_lossy().into()).collect()
        };
        let env = |c: &Command, k: &str| -> Option<String> {
            c.get_envs()
                .find(|(n, _)| *n == k)
                .and_then(|(_, v)| v.map(|v| v.to_string_lossy().into()))
        };
        let [linux, arm, win] = ALL.map(|p| p.command(&tools));
        assert_eq!(args(&HOST.command(&tools)), ["build"]);
        assert_eq!(linux.get_program(), "/v/cargo-zigbuild");
        assert_eq!(
            args(&linux),
            ["zigbuild", "--target", "x86_64-unknown-linux-gnu.2.17"]
        );
        assert_eq!(env(&linux, "RUSTC_BOOTSTRAP"), None);
        assert!(args(&arm).contains(&"-Zbuild-std=std,panic_unwind".to_string()));
        assert_eq!(env(&arm, "RUSTC").as_deref(), Some("/usr/bin/rustc"));
        assert_eq!(win.get_program(), "/usr/bin/cargo");
        assert_eq!(
            env(&win, "CARGO_TARGET_X86_64_WIN7_WINDOWS_GNU_LINKER").as_deref(),
            Some("x86_64-w64-mingw32-gcc")
        );
        assert_eq!(
            env(&win, "BINDGEN_EXTRA_CLANG_ARGS_x86_64_win7_windows_gnu").as_deref(),
            Some("-resource-dir=/clang/14")
        );
    }
}
