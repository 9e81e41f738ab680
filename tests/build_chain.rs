// Shared by build.rs and src/lib.rs (the benchmarks generate chains of any length with it).


/// Fills in the chain template: `{n}`, `{coordinates}`, `{parameters}`, and the
/// block between `#== link` and `#== end` once per link with `{k}`, `{parent}`,
/// `{joint}` and `{axis}`.
#[allow(dead_code)]
pub fn chain_source(template: &str, n: usize) -> String {
    let (head, rest) = template.split_once("#== link\n").expect("the template has a `#== link` block");
    let (block, tail) = rest.split_once("#== end\n").expect("the template has a `#== end` line");
    let coordinates: Vec<String> = (1..=n).map(|k| format!("\"q_{k}\"")).collect();
    use std::fmt::Write as _;
    let mut parameters = String::new();
    for k in 1..=n {
        let l = 0.25 + 0.05 * (k % 4) as f64;
        let m = 1.0 + 0.1 * k as f64;
        let _ = writeln!(parameters, "l_{k} = {{ unit = \"m\", default = {l} }}");
        let _ = writeln!(parameters, "m_{k} = {{ unit = \"kg\", default = {m} }}");
        let _ = writeln!(parameters, "r_{k} = {{ doc = \"rod radius\", unit = \"m\", default = 0.02 }}");
    }
    let fill = |s: &str| s.replace("{n}", &n.to_string()).replace("{coordinates}", &coordinates.join(", ")).replace("{parameters}", &parameters);
    let mut out = fill(head);
    for k in 1..=n {
        let parent = if k == 1 { "ground".to_owned() } else { format!("link_{}", k - 1) };
        let joint = if k == 1 { "0".to_owned() } else { format!("l_{}", k - 1) };
        let axis = if k % 2 == 1 { "z" } else { "y" };
        out.push_str(&block.replace("{k}", &k.to_string()).replace("{parent}", &parent).replace("{joint}", &joint).replace("{axis}", axis));
    }
    out.push_str(&fill(tail));
    out
}
