//! Assembling the FMU archive: the parts that need no cargo build, so that
//! they can be unit-tested on their own.

use std::fmt;
use std::fs::{self, File};
use std::io::{self, Write};
use std::path::{Path, PathBuf};

use zip::write::SimpleFileOptions;
use zip::CompressionMethod;

/// The FMI model identifier: names the shared library inside the FMU.
pub const MODEL_IDENTIFIER: &str = "ankle";

/// Where the host's shared library goes inside the archive (FMI 2.0, Linux
/// x86_64); [`crate::platforms`] names the others.
pub const BINARY_ENTRY: &str = "binaries/linux64/ankle.so";
pub const XML_ENTRY: &str = "modelDescription.xml";
pub const DOC_ENTRY: &str = "documentation/index.html";

/// An error with a message meant for a person.
#[derive(Debug)]
pub struct PackError(pub String);

impl fmt::Display for PackError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for PackError {}

pub type Result<T> = std::result::Result<T, PackError>;

fn io_err(what: &str, path: &Path, e: io::Error) -> PackError {
    PackError(format!("{what} {}: {e}", path.display()))
}

/// Checks that every `modelIdentifier` attribute in the model description
/// names [`MODEL_IDENTIFIER`], and that there is at least one.
pub fn check_model_description(xml: &str) -> Result<()> {
    let mut found = 0;
    let mut rest = xml;
    while let Some(i) = rest.find("modelIdentifier") {
        rest = &rest[i + "modelIdentifier".len()..];
        let after_eq = rest.trim_start();
        let Some(after_eq) = after_eq.strip_prefix('=') else {
            continue;
        };
        let after_eq = after_eq.trim_start();
        let quote = match after_eq.chars().next() {
            Some(q @ ('"' | '\'')) => q,
            _ => continue,
        };
        let value_and_rest = &after_eq[1..];
        let Some(end) = value_and_rest.find(quote) else {
            return Err(PackError(
                "modelDescription.xml: unterminated modelIdentifier attribute".into(),
            ));
        };
        let value = &value_and_rest[..end];
        if value != MODEL_IDENTIFIER {
            return Err(PackError(format!(
                "modelDescription.xml: modelIdentifier is {value:?}, but the library is \
                 packed as {BINARY_ENTRY}, so it must be {MODEL_IDENTIFIER:?}"
            )));
        }
        found += 1;
        rest = &value_and_rest[end..];
    }
    if found == 0 {
        return Err(PackError(
            "modelDescription.xml: no modelIdentifier attribute found (is there a \
             <CoSimulation modelIdentifier=\"ankle\"> element?)"
                .into(),
        ));
    }
    Ok(())
}

fn escape_html(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            _ => out.push(c),
        }
    }
    out
}

/// The text of the first level-1 heading, if any.
fn first_heading(markdown: &str) -> Option<String> {
    use pulldown_cmark::{Event, HeadingLevel, Parser, Tag, TagEnd};
    let mut in_h1 = false;
    let mut text = String::new();
    for event in Parser::new(markdown) {
        match event {
            Event::Start(Tag::Heading {
                level: HeadingLevel::H1,
                ..
            }) => in_h1 = true,
            Event::End(TagEnd::Heading(HeadingLevel::H1)) if in_h1 => {
                return Some(text.trim().to_string()).filter(|t| !t.is_empty());
            }
            Event::Text(t) | Event::Code(t) if in_h1 => text.push_str(&t),
            _ => {}
        }
    }
    None
}

/// Renders Markdown to a minimal, self-contained HTML page (no external
/// style sheets, scripts or fonts).
pub fn render_html(markdown: &str) -> String {
    use pulldown_cmark::{html, Options, Parser};
    let options = Options::ENABLE_TABLES
        | Options::ENABLE_FOOTNOTES
        | Options::ENABLE_STRIKETHROUGH
        | Options::ENABLE_TASKLISTS;
    let mut body = String::new();
    html::push_html(&mut body, Parser::new_ext(markdown, options));
    let title = first_heading(markdown).unwrap_or_else(|| MODEL_IDENTIFIER.to_string());
    format!(
        "<!DOCTYPE html>\n\
         <html lang=\"en\">\n\
         <head>\n\
         <meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>{title}</title>\n\
         <style>\n\
         body {{ font-family: sans-serif; max-width: 50em; margin: 2em auto; padding: 0 1em; line-height: 1.5; }}\n\
         pre, code {{ font-family: monospace; background: #f4f4f4; }}\n\
         pre {{ padding: 0.5em; overflow-x: auto; }}\n\
         table {{ border-collapse: collapse; }}\n\
         th, td {{ border: 1px solid #ccc; padding: 0.2em 0.5em; }}\n\
         </style>\n\
         </head>\n\
         <body>\n\
         {body}\
         </body>\n\
         </html>\n",
        title = escape_html(&title),
    )
}

/// Writes the FMU archive `out`: the model description read from `xml`,
/// each shared library `(entry, file)` of `binaries` read from its file and
/// stored as its entry (e.g. [`BINARY_ENTRY`]), and `html` as the
/// documentation page; nothing else.
///
/// The archive is written beside `out` first and renamed into place, so a
/// failed run never leaves a truncated FMU behind.
pub fn pack(xml: &Path, binaries: &[(String, PathBuf)], html: &str, out: &Path) -> Result<()> {
    let xml_bytes = fs::read(xml).map_err(|e| io_err("cannot read", xml, e))?;
    let xml_text = std::str::from_utf8(&xml_bytes)
        .map_err(|e| PackError(format!("{} is not UTF-8: {e}", xml.display())))?;
    check_model_description(xml_text)?;
    if binaries.is_empty() {
        return Err(PackError("no shared library to pack".into()));
    }
    let mut libs = Vec::with_capacity(binaries.len());
    for (entry, so) in binaries {
        let bytes = fs::read(so).map_err(|e| io_err("cannot read", so, e))?;
        if bytes.is_empty() {
            return Err(PackError(format!("{} is empty", so.display())));
        }
        libs.push((entry.as_str(), bytes));
    }

    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        fs::create_dir_all(dir).map_err(|e| io_err("cannot create directory", dir, e))?;
    }
    let mut tmp_name = out.as_os_str().to_owned();
    tmp_name.push(".partial");
    let tmp = PathBuf::from(tmp_name);

    let result = write_zip(&tmp, &xml_bytes, &libs, html.as_bytes())
        .and_then(|()| fs::rename(&tmp, out).map_err(|e| io_err("cannot write", out, e)));
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

fn write_zip(path: &Path, xml: &[u8], libs: &[(&str, Vec<u8>)], html: &[u8]) -> Result<()> {
    let zip_err = |e: zip::result::ZipError| PackError(format!("writing {}: {e}", path.display()));
    let file = File::create(path).map_err(|e| io_err("cannot create", path, e))?;
    let mut zip = zip::ZipWriter::new(file);
    let data = SimpleFileOptions::default()
        .compression_method(CompressionMethod::Deflated)
        .unix_permissions(0o644);
    let exe = data.unix_permissions(0o755);
    let entries = std::iter::once((XML_ENTRY, xml, data))
        .chain(
            libs.iter()
                .map(|(name, bytes)| (*name, bytes.as_slice(), exe)),
        )
        .chain(std::iter::once((DOC_ENTRY, html, data)));
    for (name, bytes, options) in entries {
        zip.start_file(name, options).map_err(zip_err)?;
        zip.write_all(bytes)
            .map_err(|e| io_err("cannot write", path, e))?;
    }
    zip.finish().map_err(zip_err)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Read;

    const XML: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="ankle" guid="{00000000-0000-0000-0000-000000000000}">
  <CoSimulation modelIdentifier="ankle" canHandleVariableCommunicationStepSize="true"/>
  <ModelVariables/>
  <ModelStructure/>
</fmiModelDescription>
"#;

    fn entries(path: &Path) -> Vec<(String, Vec<u8>, Option<u32>)> {
        let mut archive = zip::ZipArchive::new(File::open(path).unwrap()).unwrap();
        (0..archive.len())
            .map(|i| {
                let mut f = archive.by_index(i).unwrap();
                let name = f.name().unwrap().to_string();
                assert_eq!(f.compression(), CompressionMethod::Deflated, "{name}");
                let mut bytes = Vec::new();
                f.read_to_end(&mut bytes).unwrap();
                (name, bytes, f.unix_mode())
            })
            .collect()
    }

    #[test]
    fn pack_writes_exactly_the_three_entries() {
        let dir = tempfile::tempdir().unwrap();
        let xml = dir.path().join("modelDescription.xml");
        let so = dir.path().join("libankle.so");
        fs::write(&xml, XML).unwrap();
        let fake_so = b"\x7fELF fake shared library".repeat(100);
        fs::write(&so, &fake_so).unwrap();
        let out = dir.path().join("nested/dir/ankle.fmu");
        let html = render_html("# Ankle\n\nHello *world*.\n");

        pack(&xml, &[(BINARY_ENTRY.into(), so)], &html, &out).unwrap();

        let got = entries(&out);
        let names: Vec<&str> = got.iter().map(|(n, _, _)| n.as_str()).collect();
        assert_eq!(names, [XML_ENTRY, BINARY_ENTRY, DOC_ENTRY]);
        assert_eq!(got[0].1, XML.as_bytes());
        assert_eq!(got[1].1, fake_so);
        assert_eq!(got[2].1, html.as_bytes());
        assert_eq!(got[1].2.map(|m| m & 0o777), Some(0o755));
        assert!(!dir.path().join("nested/dir/ankle.fmu.partial").exists());
    }

    #[test]
    fn pack_stores_every_platform_between_the_xml_and_the_page() {
        let dir = tempfile::tempdir().unwrap();
        let xml = dir.path().join("m.xml");
        fs::write(&xml, XML).unwrap();
        let libs: Vec<(String, PathBuf)> = ["linux64/ankle.so", "win64/ankle.dll"]
            .iter()
            .map(|e| {
                let file = dir.path().join(e.replace('/', "_"));
                fs::write(&file, e.as_bytes()).unwrap();
                (format!("binaries/{e}"), file)
            })
            .collect();
        let out = dir.path().join("ankle.fmu");
        pack(&xml, &libs, "<p/>", &out).unwrap();
        let got = entries(&out);
        let names: Vec<&str> = got.iter().map(|(n, _, _)| n.as_str()).collect();
        assert_eq!(
            names,
            [
                XML_ENTRY,
                "binaries/linux64/ankle.so",
                "binaries/win64/ankle.dll",
                DOC_ENTRY
            ]
        );
        assert_eq!(got[2].1, b"win64/ankle.dll");
        assert!(pack(&xml, &[], "", &out).is_err());
    }

    #[test]
    fn pack_overwrites_an_existing_fmu() {
        let dir = tempfile::tempdir().unwrap();
        let xml = dir.path().join("m.xml");
        let so = dir.path().join("l.so");
        fs::write(&xml, XML).unwrap();
        fs::write(&so, b"first").unwrap();
        let out = dir.path().join("ankle.fmu");
        let libs = [(BINARY_ENTRY.to_string(), so.clone())];
        pack(&xml, &libs, "<p>1</p>", &out).unwrap();
        fs::write(&so, b"second").unwrap();
        pack(&xml, &libs, "<p>2</p>", &out).unwrap();
        let got = entries(&out);
        assert_eq!(got.len(), 3);
        assert_eq!(got[1].1, b"second");
        assert_eq!(got[2].1, b"<p>2</p>");
    }

    #[test]
    fn pack_fails_clearly_without_library() {
        let dir = tempfile::tempdir().unwrap();
        let xml = dir.path().join("m.xml");
        fs::write(&xml, XML).unwrap();
        let out = dir.path().join("ankle.fmu");
        let missing = [(BINARY_ENTRY.to_string(), dir.path().join("missing.so"))];
        let err = pack(&xml, &missing, "", &out).unwrap_err();
        assert!(err.0.contains("missing.so"), "{err}");
        assert!(!out.exists());
    }

    #[test]
    fn model_identifier_is_checked() {
        assert!(check_model_description(XML).is_ok());
        let both = XML.replace(
            "<ModelVariables/>",
            "<ModelExchange modelIdentifier='ankle'/><ModelVariables/>",
        );
        assert!(check_model_description(&both).is_ok());
        let wrong = XML.replace("modelIdentifier=\"ankle\"", "modelIdentifier=\"foot\"");
        let err = check_model_description(&wrong).unwrap_err();
        assert!(err.0.contains("\"foot\""), "{err}");
        assert!(check_model_description("<fmiModelDescription/>").is_err());
    }

    #[test]
    fn html_is_a_self_contained_page() {
        let html = render_html(
            "# The `ankle` FMU & co\n\n| a | b |\n|---|---|\n| 1 | 2 |\n\nText & more.\n",
        );
        assert!(html.starts_with("<!DOCTYPE html>"));
        assert!(
            html.contains("<title>The ankle FMU &amp; co</title>"),
            "{html}"
        );
        assert!(html.contains("<table>"));
        assert!(html.contains("Text &amp; more."));
        assert!(!html.contains("<link") && !html.contains("<script"));
        assert!(html.trim_end().ends_with("</html>"));
        assert!(render_html("no heading").contains("<title>ankle</title>"));
    }
}
