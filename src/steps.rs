//! `dcm-plan steps`: a footstep plan from a walking command (a target pose, stairs), written
//! as YAML that `plan` and `simulate` read as it is, headed by the command line that made it.

use crate::{Failure, is_stdout, usage};
use dcm_planner::footsteps::{self, FootstepSettings, Stairs};
use dcm_planner::output;
use dcm_planner::plan_file;
use std::io::Write;
use std::path::PathBuf;

/// Lines of the written plan fit in this many characters where they can (a contact a line).
const LINE_WIDTH: usize = 160;

#[derive(clap::Args)]
pub(crate) struct StepsArgs {
    /// The target pose: X,Y in m and, optionally, the final yaw in rad (turned as given:
    /// 6.2832 is a full turn left); default: 1 m straight ahead, or with --stairs to the first footstep past the last riser

    #[arg(long, value_name = "X,Y[,YAW]", value_parser = parse_target, allow_hyphen_values = true)]
    to: Option<[f64; 3]>,
    /// Stairs on the way: N steps of RISE m (negative: down), each tread TREAD m deep.
    #[arg(long, value_name = "N:RISE:TREAD", value_parser = parse_stairs, allow_hyphen_values = true)]
    stairs: Option<Stairs>,
    /// The most the body advances per step, m.
    #[arg(long, value_name = "M", default_value_t = defaults().step_length, allow_hyphen_values = true)]
    step_length: f64,
    /// Distance between the feet's centres, m.
    #[arg(long, value_name = "M", default_value_t = defaults().width, allow_hyphen_values = true)]
    width: f64,
    /// Duration of a step (single support and the double support after it), s.
    #[arg(long, value_name = "S", default_value_t = defaults().step_time, allow_hyphen_values = true)]
    step_time: f64,
    /// Duration of the double support between steps, s.
    #[arg(long, value_name = "S", default_value_t = defaults().double_support, allow_hyphen_values = true)]
    double_support: f64,
    /// The most the body turns per step, rad.
    #[arg(long, value_name = "RAD", default_value_t = defaults().max_turn, allow_hyphen_values = true)]
    max_turn: f64,
    /// The sole: length and width, m [default: 0.16,0.072].
    #[arg(long, value_name = "L,W", value_parser = parse_foot, allow_hyphen_values = true)]
    foot: Option<[f64; 2]>,
    /// Nominal CoM height, m.
    #[arg(long, value_name = "M", default_value_t = defaults().com_height, allow_hyphen_values = true)]
    com_height: f64,
    /// The planner's sampling time, s: every time of the plan is a multiple of it.
    #[arg(long, value_name = "S", default_value_t = defaults().sampling_time, allow_hyphen_values = true)]
    sampling_time: f64,
    /// Where to write the plan (YAML); `-` or absent: standard output.
    #[arg(short, long, value_name = "PLAN.yaml")]
    output: Option<PathBuf>,
}

fn defaults() -> FootstepSettings {
    FootstepSettings::default()
}

fn numbers(text: &str, separator: char) -> Option<Vec<f64>> {
    text.split(separator)
        .map(|v| v.trim().parse::<f64>().ok())
        .collect()
}

fn parse_target(text: &str) -> Result<[f64; 3], String> {
    match numbers(text, ',').as_deref() {
        Some(&[x, y]) => Ok([x, y, 0.0]),
        Some(&[x, y, yaw]) => Ok([x, y, yaw]),
        _ => Err(format!("expected X,Y or X,Y,YAW (m, m, rad), got `{text}`")),
    }
}

fn parse_stairs(text: &str) -> Result<Stairs, String> {
    let bad = || format!("expected N:RISE:TREAD (a count, then m, m), got `{text}`");
    let parts: Vec<&str> = text.split(':').collect();
    let [n, rise, tread] = parts[..] else {
        return Err(bad());
    };
    Ok(Stairs {
        steps: n.trim().parse().map_err(|_| bad())?,
        rise: rise.trim().parse().map_err(|_| bad())?,
        tread: tread.trim().parse().map_err(|_| bad())?,
    })
}

fn parse_foot(text: &str) -> Result<[f64; 2], String> {
    match numbers(text, ',').as_deref() {
        Some(&[l, w]) => Ok([l, w]),
        _ => Err(format!("expected L,W (m, m), got `{text}`")),
    }
}

impl StepsArgs {
    fn settings(&self) -> FootstepSettings {
        let mut s = FootstepSettings::default();
        s.to = self.to;
        s.stairs = self.stairs;
        s.step_length = self.step_length;
        s.width = self.width;
        s.step_time = self.step_time;
        s.double_support = self.double_support;
        s.max_turn = self.max_turn;
        s.foot = self.foot.unwrap_or(s.foot);
        s.com_height = self.com_height;
        s.sampling_time = self.sampling_time;
        s
    }

    /// The flag a setting came from, with the value given.
    fn flag(&self, field: &str) -> String {
        let name = format!("--{}", field.replace('_', "-"));
        let given = match field {
            "to" => self.to.map(|[x, y, yaw]| format!("{x},{y},{yaw}")),
            "stairs" => self
                .stairs
                .map(|s| format!("{}:{}:{}", s.steps, s.rise, s.tread)),
            "foot" => self.foot.map(|[l, w]| format!("{l},{w}")),
            "step_length" => Some(self.step_length.to_string()),
            "width" => Some(self.width.to_string()),
            "step_time" => Some(self.step_time.to_string()),
            "double_support" => Some(self.double_support.to_string()),
            "max_turn" => Some(self.max_turn.to_string()),
            "com_height" => Some(self.com_height.to_string()),
            "sampling_time" => Some(self.sampling_time.to_string()),
            _ => None,
        };
        given.map_or(name.clone(), |v| format!("{name} {v}"))
    }
}

/// `dcm-plan steps`: exit 0 with the plan written, 2 with a message naming the flag.
pub(crate) fn run(args: &StepsArgs) -> Result<(), Failure> {
    let output = (!is_stdout(&args.output))
        .then(|| output::Output::check("output", args.output.as_deref().expect("a path")))
        .transpose()
        .map_err(usage)?;
    let plan = footsteps::footsteps(&args.settings())
        .map_err(|e| usage(format!("{}: {}", args.flag(&e.field), e.message)))?;
    let mut text = format!(
        "# Made by `{}` (dcm-plan {}).\n",
        command_line(),
        env!("CARGO_PKG_VERSION")
    );
    text.push_str(&plan_file::to_value(&plan).to_yaml_block(LINE_WIDTH));
    match output {
        Some(o) => {
            let mut commit = output::Commit::default();
            commit.stage(&o, text.into_bytes()).map_err(usage)?;
            commit
                .commit()
                .map_err(|message| Failure { code: 1, message })
        }
        None => {
            let mut out = std::io::stdout().lock();
            out.write_all(text.as_bytes())
                .and_then(|()| out.flush())
                .map_err(|e| Failure {
                    code: 1,
                    message: format!("standard output: {e}; the plan was not written in full"),
                })
        }
    }
}

/// The command line as a shell would take it back: `dcm-plan` and the arguments, quoted
/// where they need it.
fn command_line() -> String {
    std::iter::once("dcm-plan".to_string())
        .chain(
            std::env::args_os()
                .skip(1)
                .map(|a| shell_word(&a.to_string_lossy())),
        )
        .collect::<Vec<_>>()
        .join(" ")
}

/// `word` quoted for a POSIX shell if it needs it; control characters (which would end the
/// comment's line) as `$'…'` escapes.
fn shell_word(word: &str) -> String {
    let plain = |c: char| c.is_ascii_alphanumeric() || "_-+=.,:/@%".contains(c);
    if !word.is_empty() && word.chars().all(plain) {
        return word.to_string();
    }
    if word.chars().any(char::is_control) {
        let escaped: String = word
            .chars()
            .map(|c| match c {
                '\'' => "\\'".to_string(),
                '\\' => "\\\\".to_string(),
                c if c.is_control() && (c as u32) < 0x80 => format!("\\x{:02x}", c as u32),
                c if c.is_control() => format!("\\u{:04x}", c as u32),
                c => c.to_string(),
            })
            .collect();
        return format!("$'{escaped}'");
    }
    format!("'{}'", word.replace('\'', "'\\''"))
}

#[cfg(test)]
mod tests {
    use super::shell_word;

    #[test]
    fn words_are_quoted_only_where_a_shell_needs_it() {
        assert_eq!(shell_word("--to"), "--to");
        assert_eq!(shell_word("-1.5,0,3.14"), "-1.5,0,3.14");
        assert_eq!(shell_word("my plan.yaml"), "'my plan.yaml'");
        assert_eq!(shell_word("it's"), "'it'\\''s'");
        assert_eq!(shell_word(""), "''");
        assert_eq!(shell_word("a\nb"), "$'a\\x0ab'");
    }
}
