//! The one conversion from command-line options to a zenoh [`zenoh::Config`].
//!
//! Peer mode; listening on loopback only (`tcp/127.0.0.1:7447` for a node unless told otherwise); multicast
//! scouting off unless asked. A listen endpoint off loopback needs `allow_remote`, whether it comes from
//! `--listen` or from a zenoh configuration file (`--zenoh-config`, for TLS and access control: README).

/// Network options shared by `serve`, `replay` and the clients.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct NetOptions {
    /// Endpoints to listen on, e.g. `tcp/127.0.0.1:7447`. Empty: listen nowhere (a client that only connects).
    pub listen: Vec<String>,
    /// Endpoints to connect to.
    pub connect: Vec<String>,
    /// Join UDP multicast scouting (off by default).
    pub multicast: bool,
    /// Allow listening on a non-loopback address.
    pub allow_remote: bool,
    /// A zenoh configuration file (JSON5) read first: TLS, access control, authentication. `listen` and
    /// `connect` replace its endpoints when not empty; `mode` is peer unless it says otherwise; multicast
    /// scouting is off unless `multicast`.
    pub config_file: Option<std::path::PathBuf>,
}

/// The default endpoint of `sphflume serve`.
pub const DEFAULT_LISTEN: &str = "tcp/127.0.0.1:7447";

fn host_of(endpoint: &str) -> Result<&str, String> {
    let addr = ["tcp/", "tls/", "quic/"]
        .iter()
        .find_map(|p| endpoint.strip_prefix(p))
        .ok_or_else(|| {
            format!("endpoint {endpoint:?}: only tcp/HOST:PORT (or tls/, quic/ with a zenoh built for them) endpoints")
        })?;
    let addr = addr.split('#').next().unwrap_or(addr);
    let (host, port) = addr
        .rsplit_once(':')
        .ok_or_else(|| format!("endpoint {endpoint:?}: no port (tcp/HOST:PORT)"))?;
    port.parse::<u16>()
        .map_err(|_| format!("endpoint {endpoint:?}: port {port:?} is not a number 0 to 65535"))?;
    Ok(host.trim_start_matches('[').trim_end_matches(']'))
}

fn is_loopback(host: &str) -> bool {
    host == "localhost"
        || host
            .parse::<std::net::IpAddr>()
            .map(|ip| ip.is_loopback())
            .unwrap_or(false)
}

/// Check the options and build the zenoh configuration.
pub fn zenoh_config(o: &NetOptions) -> Result<zenoh::Config, String> {
    for e in &o.connect {
        host_of(e).map_err(|r| format!("--connect: {r}"))?;
    }
    let json = |v: &[String]| serde_json::to_string(v).expect("strings serialise");
    let mut c = match &o.config_file {
        Some(p) => zenoh::Config::from_file(p)
            .map_err(|e| format!("--zenoh-config {}: {e}", p.display()))?,
        None => zenoh::Config::default(),
    };
    let set = |c: &mut zenoh::Config, k: &str, v: &str| {
        c.insert_json5(k, v)
            .map_err(|e| format!("zenoh configuration {k} = {v}: {e}"))
    };
    if o.config_file.is_none() || c.get_json("mode").ok().as_deref() == Some("null") {
        set(&mut c, "mode", "\"peer\"")?;
    }
    if o.config_file.is_none() || !o.listen.is_empty() {
        set(&mut c, "listen/endpoints", &json(&o.listen))?;
    }
    if o.config_file.is_none() || !o.connect.is_empty() {
        set(&mut c, "connect/endpoints", &json(&o.connect))?;
    }
    // Every endpoint the session will listen on, from the options or the file, is checked.
    let listen: serde_json::Value = c
        .get_json("listen/endpoints")
        .ok()
        .and_then(|j| serde_json::from_str(&j).ok())
        .unwrap_or(serde_json::Value::Null);
    let mut endpoints = Vec::new();
    let mut collect = |v: &serde_json::Value| match v {
        serde_json::Value::String(s) => endpoints.push(s.clone()),
        serde_json::Value::Array(a) => {
            endpoints.extend(a.iter().filter_map(|e| e.as_str().map(str::to_string)))
        }
        _ => {}
    };
    match &listen {
        serde_json::Value::Object(per_mode) => per_mode.values().for_each(&mut collect),
        v => collect(v),
    }
    for e in &endpoints {
        let host = host_of(e).map_err(|r| format!("--listen: {r}"))?;
        if !is_loopback(host) && !o.allow_remote {
            return Err(format!(
                "--listen {e}: {host} is not a loopback address; the node would be reachable from other \
                 machines. Pass --allow-remote to mean it."
            ));
        }
    }
    set(
        &mut c,
        "scouting/multicast/enabled",
        if o.multicast { "true" } else { "false" },
    )?;
    Ok(c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn remote_listening_needs_the_flag_and_endpoints_are_checked() {
        let mut o = NetOptions {
            listen: vec!["tcp/0.0.0.0:7447".into()],
            ..Default::default()
        };
        let e = zenoh_config(&o).unwrap_err();
        assert!(e.contains("--allow-remote"), "{e}");
        o.allow_remote = true;
        assert!(zenoh_config(&o).is_ok());
        for ok in ["tcp/127.0.0.1:0", "tcp/localhost:7447", "tcp/[::1]:7447"] {
            let o = NetOptions {
                listen: vec![ok.into()],
                ..Default::default()
            };
            assert!(zenoh_config(&o).is_ok(), "{ok}");
        }
        // A configuration file's endpoints are checked too.
        let file = std::env::temp_dir().join(format!("sphflume-zcfg-{}.json5", std::process::id()));
        std::fs::write(
            &file,
            "{ // TLS and access control come from such a file\n listen: { endpoints: [\"tcp/0.0.0.0:7447\"] },\n}\n",
        )
        .unwrap();
        let mut o = NetOptions {
            config_file: Some(file.clone()),
            ..Default::default()
        };
        let e = zenoh_config(&o).unwrap_err();
        assert!(e.contains("0.0.0.0") && e.contains("--allow-remote"), "{e}");
        o.listen = vec!["tcp/127.0.0.1:7447".into()];
        assert!(
            zenoh_config(&o).is_ok(),
            "--listen replaces the file's endpoints"
        );
        o.config_file = Some(file.with_extension("missing"));
        assert!(zenoh_config(&o).unwrap_err().contains("--zenoh-config"));
        for bad in ["udp/127.0.0.1:1", "tcp/127.0.0.1", "tcp/127.0.0.1:99999"] {
            let o = NetOptions {
                connect: vec![bad.into()],
                ..Default::default()
            };
            assert!(zenoh_config(&o).is_err(), "{bad}");
        }
    }
}
