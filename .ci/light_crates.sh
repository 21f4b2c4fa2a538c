#!/usr/bin/env bash
# The light crates pull no ML stack, async runtime, DDS or HTTP client (issue 35): each of
# core, metrics, candidates, dwa and overlay with its default features, and vltgs-vlm without
# `http` (the selector trait and the offline selectors); vltgs-eval without the async and
# network stack; vltgs-walkable (a model crate: burn) without them. `cargo tree` reads Cargo.lock only: it builds nothing.
set -euo pipefail
cd "$(dirname "$0")/.."
heavy='^(burn[a-z-]*|tokio|rustdds|ros2-client|reqwest|hyper) '
label='no burn, tokio, DDS or HTTP client'
status=0
check() {
    local what=$1
    shift
    local found
    found=$(cargo tree "$@" -e normal --prefix none --locked | grep -E "$heavy" | cut -d' ' -f1 | sort -u | tr '\n' ' ' || true)
    if [ -n "$found" ]; then
        echo "$what pulls $found" >&2
        status=1
    else
        echo "$what: $label"
    fi
}
for crate in vltgs-core vltgs-metrics vltgs-candidates vltgs-dwa vltgs-overlay; do
    check "$crate" -p "$crate"
done
check "vltgs-vlm without http" -p vltgs-vlm --no-default-features
# The benchmark library scores offline selectors and a caller's VLM: burn (the generator), but no
# async runtime, DDS or HTTP client of its own.
heavy='^(tokio|rustdds|ros2-client|reqwest|hyper) '
label='no tokio, DDS or HTTP client'
check "vltgs-eval" -p vltgs-eval
# The walkable-ground model is a model crate (burn) whose selector speaks the selector trait
# without vltgs-vlm's HTTP client.
check "vltgs-walkable" -p vltgs-walkable
exit $status
