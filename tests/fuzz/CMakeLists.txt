# [hardening] libFuzzer targets (stub; see issue #10).
