//! One-line messages for TOML errors in the files users write (scenarios, weather mappings).

/// Where the error is, the line itself (which names the field), and what is wrong:
/// `line 3 (`seed = "seven"`): invalid type: string "seven", expected u64`.
pub(crate) fn describe_toml_error(error: &toml::de::Error, text: &str) -> String {
    let message = error.message().trim_end().replace('\n', " ");
    let Some(span) = error.span() else { return message };
    let line_number = text[..span.start.min(text.len())].matches('\n').count() + 1;
    let line = text.lines().nth(line_number - 1).unwrap_or("").trim();
    format!("line {line_number} (`{line}`): {message}")
}
