//! Whom an action addresses: the ROS node puts the partner into each BML
//! document it publishes as a `<gaze>` at the partner's TF frame (REP-155's
//! `person_<id>`, the mapping's `[tf] person_frame`), starting with the
//! speech when there is one, so that a gaze controller turns to the person
//! spoken to. Only the ROS output carries it (the profile's actions are the
//! same everywhere else), and only when there is a partner.

/// `doc` (one BML document) with a gaze at `target` after its opening tag;
/// unchanged if it is not a `<bml …>` document with an `id`.
pub fn with_gaze(doc: &str, target: &str) -> String {
    let Some(open_end) = doc.strip_prefix("<bml").and_then(|_| doc.find('>')) else {
        return doc.to_string();
    };
    let (head, rest) = doc.split_at(open_end + 1);
    let Some(id) = attr(head, "id") else {
        return doc.to_string();
    };
    let speech = format!("<speech id=\"{id}-speech\"");
    let start = if rest.contains(&speech) {
        format!(" start=\"{id}-speech:start\"")
    } else {
        String::new()
    };
    format!(
        "{head}<gaze id=\"{id}-gaze\" target=\"{}\" influence=\"HEAD\"{start}/>{rest}",
        escape(target)
    )
}

/// The value of attribute `name` in an opening tag.
fn attr<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let from = tag.find(&key)? + key.len();
    let len = tag.get(from..)?.find('"')?;
    tag.get(from..from + len)
}

/// Text safe in an XML attribute.
fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('"', "&quot;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_gaze_names_the_partners_frame_and_starts_with_the_speech() {
        let doc = r#"<bml xmlns="http://www.bml-initiative.org/bml/bml-1.0" id="a1" characterId="ROBIN"><speech id="a1-speech"><text>Hi</text></speech></bml>"#;
        let out = with_gaze(doc, "person_anna");
        assert_eq!(
            out,
            r#"<bml xmlns="http://www.bml-initiative.org/bml/bml-1.0" id="a1" characterId="ROBIN"><gaze id="a1-gaze" target="person_anna" influence="HEAD" start="a1-speech:start"/><speech id="a1-speech"><text>Hi</text></speech></bml>"#
        );
        let silent = r#"<bml id="a2"><gesture id="a2-gesture" lexeme="WAVE"/></bml>"#;
        assert_eq!(
            with_gaze(silent, "person_&\"x"),
            r#"<bml id="a2"><gaze id="a2-gaze" target="person_&amp;&quot;x" influence="HEAD"/><gesture id="a2-gesture" lexeme="WAVE"/></bml>"#
        );
        assert_eq!(with_gaze("<fml/>", "p"), "<fml/>");
    }
}
