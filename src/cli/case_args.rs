//! Command-line flags for one case (shared by `simulate` and `linear`), built at run time from
//! the parameter table [`model::case::params::PARAMS`]: one flag per entry (`--p`, `--tau-d`,
//! ...), with the entry's unit, default and range as help. Every flag left out keeps the
//! MODEL.md default; validation happens in [`model::case::CaseParams::resolve`].

use clap::{Arg, ArgMatches, Command};
use model::case::params::{PARAMS, ParamSpec};
use model::case::{CaseParams, Scenario};
use model::error::Error;

/// Flags that set one case's parameters: the scenario and the values given, as written.
#[derive(Debug, Clone, Default)]
pub struct CaseArgs {
    /// `--scenario` (default step).
    pub scenario: Option<String>,
    /// The parameters given on the command line, in table order, with their text.
    pub given: Vec<(&'static ParamSpec, String)>,
}

impl CaseArgs {
    /// The case parameters these flags describe (not yet validated):
    /// [`model::inputs::case_params`].
    pub fn params(&self) -> Result<CaseParams, Error> {
        model::inputs::case_params(self.scenario.as_deref(), &self.given)
    }
}

impl clap::FromArgMatches for CaseArgs {
    fn from_arg_matches(m: &ArgMatches) -> Result<Self, clap::Error> {
        let mut a = CaseArgs::default();
        a.update_from_arg_matches(m)?;
        Ok(a)
    }

    fn update_from_arg_matches(&mut self, m: &ArgMatches) -> Result<(), clap::Error> {
        if let Some(s) = m.get_one::<String>("scenario") {
            self.scenario = Some(s.clone());
        }
        for spec in PARAMS {
            if let Some(v) = m.get_one::<String>(spec.name) {
                self.given.retain(|(s, _)| s.name != spec.name);
                self.given.push((spec, v.clone()));
            }
        }
        self.given
            .sort_by_key(|(s, _)| PARAMS.iter().position(|t| t.name == s.name));
        Ok(())
    }
}

impl clap::Args for CaseArgs {
    fn augment_args(cmd: Command) -> Command {
        let cmd = cmd.arg(
            Arg::new("scenario")
                .long("scenario")
                .value_name("NAME")
                .help(format!(
                    "Scenario: {}; default {}",
                    Scenario::names(|r| format!("{} ({})", r.name, r.doc)),
                    Scenario::default().name()
                )),
        );
        cmd.args(PARAMS.iter().map(|spec| {
            Arg::new(spec.name)
                .long(&spec.flag[2..])
                .value_name(spec.value_name)
                .help(spec.help())
                .allow_hyphen_values(true)
        }))
    }

    fn augment_args_for_update(cmd: Command) -> Command {
        Self::augment_args(cmd)
    }
}

/// A parameter error as the command line reports it: the library names the parameter, this
/// adds the flag that sets it (from the parameter table), e.g. `tau_d_s (--tau-d) = -1: ...`.
pub fn name_flags(e: model::Error) -> model::Error {
    match e {
        model::Error::Param {
            name,
            value,
            allowed,
        } => match model::case::params::flag_of(name) {
            Some(flag) => {
                model::Error::Input(format!("{name} ({flag}) = {value}: must be {allowed}"))
            }
            None => model::Error::Param {
                name,
                value,
                allowed,
            },
        },
        e => e,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::{Args, FromArgMatches};
    use model::case::params::When;

    /// Every table entry has its flag, and a value given there lands in that parameter.
    #[test]
    fn every_param_has_a_flag() {
        let cmd = CaseArgs::augment_args(Command::new("t"));
        for spec in PARAMS {
            let v = match spec.kind.words().last() {
                _ if spec.name == "material" => "linear",
                Some(word) if matches!(spec.kind, model::case::params::Kind::Word(_)) => word,
                _ => "8",
            };
            // a flag that acts only under another setting gets it (a case without refuses it)
            let mut args = vec!["t", spec.flag, v];
            match spec.needs.map(|n| n.when) {
                Some(When::Material(m)) => args.extend(["--material", m.name()]),
                Some(When::Scenario(s)) => args.extend(["--scenario", s.name()]),
                Some(When::Positive(name) | When::NonZero(name)) => {
                    args.extend([model::case::params::flag_of(name).unwrap(), "1"])
                }
                Some(When::Word(name, word)) => {
                    args.extend([model::case::params::flag_of(name).unwrap(), word])
                }
                None => {}
            }
            let m = cmd.clone().try_get_matches_from(args).unwrap();
            let p = CaseArgs::from_arg_matches(&m).unwrap().params().unwrap();
            let got = (spec.raw)(&p).unwrap();
            println!("{} {v} -> {:?}", spec.flag, got);
            assert_eq!(got, spec.parse_text(v).unwrap(), "{}", spec.name);
        }
        let m = cmd
            .try_get_matches_from(["t", "--p", "-5", "--scenario", "unbalance"])
            .unwrap();
        let p = CaseArgs::from_arg_matches(&m).unwrap().params().unwrap();
        assert_eq!((p.p_a_per_m, p.scenario), (-5.0, Scenario::Unbalance));
    }
}
