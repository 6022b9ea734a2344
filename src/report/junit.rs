//! JUnit XML for `appraise test --junit`, the report CI dashboards read:
//! one `<testsuite>`, one `<testcase>` per scenario, a `<failure>` with the
//! reasons for each one that failed.

use std::io;

use quick_xml::Writer;
use quick_xml::events::{BytesDecl, BytesText};

/// One scenario's result.
#[derive(Debug, Clone)]
pub struct Case {
    /// The scenario's name.
    pub name: String,
    /// The scenario file.
    pub file: String,
    /// Seconds it took.
    pub seconds: f64,
    /// Why it failed (empty: it passed).
    pub failures: Vec<String>,
}

/// The whole report as a document.
pub fn document(suite: &str, cases: &[Case]) -> io::Result<Vec<u8>> {
    let mut buf = Vec::new();
    let mut w = Writer::new_with_indent(&mut buf, b' ', 2);
    w.write_event(quick_xml::events::Event::Decl(BytesDecl::new(
        "1.0",
        Some("UTF-8"),
        None,
    )))?;
    let failures = cases.iter().filter(|c| !c.failures.is_empty()).count();
    let seconds: f64 = cases.iter().map(|c| c.seconds).sum();
    w.create_element("testsuites").write_inner_content(|w| {
        w.create_element("testsuite")
            .with_attribute(("name", suite))
            .with_attribute(("tests", cases.len().to_string().as_str()))
            .with_attribute(("failures", failures.to_string().as_str()))
            .with_attribute(("errors", "0"))
            .with_attribute(("time", format!("{seconds:.3}").as_str()))
            .write_inner_content(|w| {
                for c in cases {
                    let case = w
                        .create_element("testcase")
                        .with_attribute(("name", c.name.as_str()))
                        .with_attribute(("classname", suite))
                        .with_attribute(("file", c.file.as_str()))
                        .with_attribute(("time", format!("{:.3}", c.seconds).as_str()));
                    if c.failures.is_empty() {
                        case.write_empty()?;
                    } else {
                        case.write_inner_content(|w| {
                            let first = c.failures.first().map_or("", String::as_str);
                            w.create_element("failure")
                                .with_attribute(("message", first))
                                .write_text_content(BytesText::new(&c.failures.join("\n")))?;
                            Ok(())
                        })?;
                    }
                }
                Ok(())
            })?;
        Ok(())
    })?;
    buf.push(b'\n');
    Ok(buf)
}
