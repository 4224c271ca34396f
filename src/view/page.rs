//! The skeleton both viewer pages share: the head (a security policy that
//! forbids everything from the network, the title, the embedded font, the
//! common styles), the end (the page's data as JSON made safe for a
//! `<script>` element, the page's script, the closing tags), and the
//! base64 the font is embedded with.

use crate::render;

pub(super) fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for c in bytes.chunks(3) {
        let b = [c[0], c.get(1).copied().unwrap_or(0), c.get(2).copied().unwrap_or(0)];
        let v = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for i in 0..4 {
            if i <= c.len() {
                out.push(A[((v >> (18 - 6 * i)) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// The start of a viewer page up to and including `<body>`: the security
/// policy (nothing from the network), the title, the embedded font and
/// the styles (`CSS`, then `extra_css`).
pub(super) fn page_start(title: &str, capacity: usize, extra_css: &str) -> String {
    let mut page = String::with_capacity(capacity);
    page.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    page.push_str("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n");
    page.push_str(
        "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; \
         style-src 'unsafe-inline'; script-src 'unsafe-inline'; font-src data:; img-src data:\">\n",
    );
    page.push_str(&format!("<title>{}</title>\n<style>\n", render::escape(title)));
    page.push_str(&format!(
        "@font-face {{ font-family: \"{f}\"; font-weight: normal; src: url(data:font/ttf;base64,{}) format(\"truetype\"); }}\n\
         @font-face {{ font-family: \"{f}\"; font-weight: bold; src: url(data:font/ttf;base64,{}) format(\"truetype\"); }}\n",
        base64(render::bundled_font()),
        base64(render::bundled_bold_font()),
        f = render::FAMILY,
    ));
    page.push_str(CSS);
    page.push_str(extra_css);
    page.push_str("</style>\n</head>\n<body>\n");
    page
}

/// The end of a viewer page, after its opening `<script>` tag for the
/// data: the page's data (JSON made [`script_safe`]), its script, and the
/// closing tags.
pub(super) fn page_end(mut page: String, data: &str, script: &str) -> String {
    page.push_str(data);
    page.push_str("</script>\n<script>\n");
    page.push_str(script);
    page.push_str("</script>\n</body>\n</html>\n");
    page
}

/// Makes JSON safe to put inside a `<script>` element.
pub(super) fn script_safe(json: String) -> String {
    json.replace('<', "\\u003c").replace('>', "\\u003e").replace('&', "\\u0026")
}

const CSS: &str = r##"
* { box-sizing: border-box; }
body { margin: 0; font-family: "Aqmaps Sans", "DejaVu Sans", Verdana, Arial, sans-serif; color: #1b2330; background: #eef0f3; }
#controls { position: sticky; top: 0; z-index: 2; display: flex; gap: 6px; align-items: center; padding: 8px 12px; background: #1b2330; color: #fff; flex-wrap: wrap; }
#controls button { font: inherit; min-width: 40px; padding: 4px 10px; border: 1px solid #5a6374; border-radius: 4px; background: #2c3646; color: #fff; cursor: pointer; }
#controls button:hover { background: #3b4960; }
#move { flex: 1 1 240px; }
#move-info { flex: 1 1 100%; font-size: 14px; min-height: 1.3em; }
#layout { display: flex; gap: 12px; padding: 12px; align-items: flex-start; }
#map { flex: 1 1 auto; min-width: 0; background: #fff; border-radius: 6px; box-shadow: 0 1px 3px rgba(0,0,0,.15); }
#map svg { display: block; width: 100%; height: auto; }
#panel { flex: 0 0 300px; background: #fff; border-radius: 6px; padding: 4px 14px 10px; box-shadow: 0 1px 3px rgba(0,0,0,.15); font-size: 14px; }
#panel h2 { font-size: 15px; margin: 12px 0 6px; }
#panel dl { display: grid; grid-template-columns: auto 1fr; gap: 3px 10px; margin: 0; }
#panel dt { color: #5b6574; }
#panel dd { margin: 0; overflow-wrap: anywhere; }
#panel ul { margin: 0; padding-left: 18px; }
#panel li { cursor: pointer; }
#panel li:hover { text-decoration: underline; }
.hint { color: #5b6574; margin: 0; }
.swatch { display: inline-block; width: 12px; height: 12px; border-radius: 50%; border: 1px solid #333; vertical-align: -1px; margin-right: 4px; }
.sensor { cursor: pointer; }
.sensor:hover > g > circle:first-child, .sensor.selected > g > circle:first-child { stroke: #e11d48; stroke-width: 3.5; }
.sensor.pending { opacity: .45; }
.sensor.pending.selected, .sensor.pending:hover { opacity: 1; }
.sensor.just-read > g > circle:first-child { stroke: #e11d48; stroke-width: 4; }
#overlay { pointer-events: none; }
#tooltip { position: fixed; z-index: 3; max-width: 320px; padding: 6px 9px; background: rgba(27,35,48,.95); color: #fff; border-radius: 4px; font-size: 13px; pointer-events: none; white-space: pre-line; }
@media (max-width: 900px) { #layout { flex-direction: column; } #panel { flex-basis: auto; width: 100%; } }
"##;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_the_standard_alphabet() {
        assert_eq!(base64(b""), "");
        assert_eq!(base64(b"f"), "Zg==");
        assert_eq!(base64(b"fo"), "Zm8=");
        assert_eq!(base64(b"foo"), "Zm9v");
        assert_eq!(base64(b"foobar"), "Zm9vYmFy");
        assert_eq!(base64(&[0xff, 0xfe, 0x00]), "//4A");
    }
}
