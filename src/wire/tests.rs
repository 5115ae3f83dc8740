//! The committed schemas are current; commands parse or say why not; base64 is the RFC's.

use super::*;

#[test]
fn committed_message_schemas_are_current() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("schemas");
    for (name, text) in all_schemas() {
        let committed = std::fs::read_to_string(dir.join(&name))
            .unwrap_or_else(|e| panic!("schemas/{name}: {e}"));
        assert!(
            committed == text,
            "schemas/{name} is stale: run `cargo run -- schema --all schemas`"
        );
    }
}

#[test]
fn commands_parse_or_say_why_not() {
    let ok =
        parse_command(br#"{"schema":"sphflume.paddle_cmd.v1","t_s":0.1,"x_m":0.01,"u_m_s":0.0}"#)
            .unwrap();
    assert_eq!(ok, PaddleCmdMsg::new(0.1, 0.01, 0.0));
    for (bad, why) in [
        (
            &br#"{"schema":"sphflume.paddle_cmd.v2","t_s":0.1,"x_m":0.0,"u_m_s":0.0}"#[..],
            "unknown variant",
        ),
        (
            br#"{"schema":"sphflume.paddle_cmd.v1","t_s":"soon","x_m":0.0,"u_m_s":0.0}"#,
            "invalid type",
        ),
        (
            br#"{"schema":"sphflume.paddle_cmd.v1","t_s":0.1,"x_m":0.0}"#,
            "missing field `u_m_s`",
        ),
        (
            br#"{"schema":"sphflume.paddle_cmd.v1","t_s":1e999,"x_m":0.0,"u_m_s":0.0}"#,
            "number out of range",
        ),
        (b"\xff\xfe", "expected value"),
    ] {
        let e = parse_command(bad).unwrap_err();
        assert!(e.contains(why), "{e}");
    }
    assert!(parse_command(&vec![b' '; MAX_COMMAND_BYTES + 1])
        .unwrap_err()
        .contains("limit"));
}

#[test]
fn base64_matches_the_rfc_examples() {
    for (i, o) in [
        ("", ""),
        ("f", "Zg=="),
        ("fo", "Zm8="),
        ("foo", "Zm9v"),
        ("foobar", "Zm9vYmFy"),
    ] {
        assert_eq!(base64(i.as_bytes()), o);
    }
}

#[test]
fn mcap_topics_start_with_a_slash_and_old_ones_still_map() {
    for t in Topic::ALL {
        assert_eq!(t.mcap_topic(), format!("/{}", t.name()));
        assert_eq!(Topic::from_mcap_topic(t.mcap_topic()), Some(t));
        assert_eq!(
            Topic::from_mcap_topic(t.name()),
            Some(t),
            "a recording made before the `/`"
        );
    }
    assert_eq!(Topic::from_mcap_topic("//gauges"), None);
}
