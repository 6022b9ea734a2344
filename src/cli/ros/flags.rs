//! The flags of `ros` and the environment's ROS settings
//! (`RMW_IMPLEMENTATION`, `ROS_DOMAIN_ID`, the localhost range), checked
//! before anything is opened.

use super::Args;
use crate::config::{Rate, SessionConfig, TickRate};
use crate::ros::keys::Scheme;
use crate::ros::node::NodeConfig;

/// A ROS 2 middleware.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum Rmw {
    /// DDS, as rmw_fastrtps_cpp and rmw_cyclonedds_cpp speak it.
    Dds,
    /// rmw_zenoh_cpp.
    Zenoh,
}

/// The middleware the flags and `RMW_IMPLEMENTATION` choose.
pub(super) fn rmw(args: &Args) -> Rmw {
    args.rmw
        .unwrap_or_else(|| match std::env::var("RMW_IMPLEMENTATION").as_deref() {
            Ok("rmw_zenoh_cpp") => Rmw::Zenoh,
            _ => Rmw::Dds,
        })
}

/// The domain id: `--domain`, else `ROS_DOMAIN_ID`, else 0.
fn domain(args: &Args) -> Result<u32, String> {
    let id = match (args.domain, std::env::var("ROS_DOMAIN_ID")) {
        (Some(d), _) => d,
        (None, Ok(v)) if !v.trim().is_empty() => v
            .trim()
            .parse()
            .map_err(|_| format!("ROS_DOMAIN_ID=`{v}` is not a domain id (0 to 232)"))?,
        _ => 0,
    };
    // DDS maps a domain to UDP ports: 232 is the last that fits.
    if id > 232 {
        return Err(format!("domain {id} is out of range: ROS 2 domain ids are 0 to 232"));
    }
    Ok(id)
}

/// `--localhost-only` or the environment's way of saying it.
pub(super) fn localhost_only(args: &Args) -> bool {
    args.localhost_only
        || std::env::var("ROS_AUTOMATIC_DISCOVERY_RANGE").is_ok_and(|v| v.eq_ignore_ascii_case("LOCALHOST"))
        || std::env::var("ROS_LOCALHOST_ONLY").is_ok_and(|v| v == "1")
}

/// The flags that need more than clap's checks; the session's settings
/// (ticks at `--tick-rate`, `--seed`).
pub(super) fn check(args: &Args) -> Result<SessionConfig, String> {
    let ticks = TickRate::new(args.tick_rate).map_err(|e| format!("--tick-rate {e}"))?;
    domain(args)?;
    if rmw(args) == Rmw::Dds {
        let zenoh_only = [
            (!args.connect.is_empty(), "--connect"),
            (!args.listen.is_empty(), "--listen"),
            (args.scouting, "--scouting"),
            (args.humble, "--humble"),
            (args.bridge, "--bridge"),
        ];
        if let Some((_, flag)) = zenoh_only.iter().find(|(set, _)| *set) {
            return Err(format!(
                "`{flag}` is a zenoh flag, and the middleware is DDS: add `--rmw zenoh` (or set RMW_IMPLEMENTATION=rmw_zenoh_cpp)"
            ));
        }
    } else if args.localhost_only {
        return Err(
            "`--localhost-only` is a DDS flag: zenoh listens and connects where `--listen` and `--connect` say".into(),
        );
    }
    ros_names(&args.namespace, &args.name)?;
    Ok(SessionConfig {
        rate: Rate::from(ticks),
        ..SessionConfig::seeded(args.seed)
    })
}

/// The zenoh session's configuration from the flags and `ROS_DOMAIN_ID`.
pub(super) fn node_config(args: &Args) -> NodeConfig {
    let scheme = match (args.humble, args.bridge) {
        (true, _) => Scheme::Humble,
        (_, true) => Scheme::Bridge,
        _ => Scheme::RmwZenoh,
    };
    let domain = domain(args).unwrap_or(0);
    let connect = if args.connect.is_empty() && args.listen.is_empty() {
        vec!["tcp/127.0.0.1:7447".to_string()]
    } else {
        args.connect.clone()
    };
    NodeConfig {
        domain,
        namespace: args.namespace.clone(),
        name: args.name.clone(),
        scheme,
        connect,
        listen: args.listen.clone(),
        scouting: args.scouting,
    }
}

/// A namespace is `/` or `/a/b` and a node name a word, as ROS 2 names are.
fn ros_names(namespace: &str, name: &str) -> Result<(), String> {
    let word = |w: &str| {
        w.chars().next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
            && w.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
    };
    if !word(name) {
        return Err(format!(
            "--name `{name}` is not a ROS 2 node name (letters, digits and `_`, not first a digit)"
        ));
    }
    let ns_ok = namespace == "/"
        || (namespace.starts_with('/') && !namespace.ends_with('/') && namespace[1..].split('/').all(word));
    if !ns_ok {
        return Err(format!(
            "--namespace `{namespace}` is not a ROS 2 namespace (`/` or `/robot/arm`)"
        ));
    }
    Ok(())
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)] // tests may panic
mod tests {
    use clap::Parser;

    use super::*;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        args: Args,
    }

    /// `check` on these flags (nothing is opened).
    fn checked(flags: &[&str]) -> Result<(), String> {
        let cli = Cli::try_parse_from(std::iter::once("ros").chain(flags.iter().copied())).unwrap();
        check(&cli.args).map(|_| ())
    }

    /// A zenoh flag on DDS, and a DDS flag on zenoh, say which middleware
    /// to choose; domains past 232 are refused.
    #[test]
    fn flags_of_the_other_middleware_are_refused_with_the_way_out() {
        let e = checked(&["--rmw", "dds", "--listen", "tcp/127.0.0.1:7447"]).unwrap_err();
        assert!(
            e.contains("`--listen` is a zenoh flag") && e.contains("--rmw zenoh"),
            "{e}"
        );
        assert!(checked(&["--rmw", "zenoh", "--listen", "tcp/127.0.0.1:7447"]).is_ok());
        let e = checked(&["--rmw", "zenoh", "--localhost-only"]).unwrap_err();
        assert!(e.contains("DDS flag"), "{e}");
        assert!(checked(&["--rmw", "dds", "--localhost-only", "--domain", "232"]).is_ok());
        let e = checked(&["--rmw", "dds", "--domain", "233"]).unwrap_err();
        assert!(e.contains("0 to 232"), "{e}");
    }
}
