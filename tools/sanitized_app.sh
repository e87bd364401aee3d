#!/bin/sh
# Runs the sanitizer build of the app (ctest's command-line and window tests, in build-asan) with
# the GL driver kept loaded until the process exits.
#
# Why: Mesa's software driver (swrast_dri.so, llvmpipe under Xvfb) keeps two 56-byte blocks of
# its shader compiler reachable only from its own globals, and the driver is dlclose'd when the
# GL display closes. At exit LeakSanitizer then finds the 112 bytes unreachable and, the module
# gone, names no module or function for them ("<unknown module>"), so no suppression can match
# them. Preloaded, the driver is never unloaded: the blocks stay reachable and nothing is
# reported, while a leak of ours still is (tools/lsan.supp, ctest lsan.own_leak_still_fails).
#   tools/sanitized_app.sh BINARY [ARGS...]
#
# Only where the command can open a GL display: the driver (Mesa with its LLVM) costs about 0.1 CPU s
# of start-up a process under the sanitizers, and the command-line tests start the app some 300
# times for subcommands that never load it (render, bench without --gl, gen-*, probe). Anything
# else (the viewer, bench --gl, study, whose methods include the GL renderer, tools/plain_gl)
# still gets it. Should one of those subcommands come to open a display, its run reports the
# driver's 112 bytes and fails, never silently (as cli.study_cli did when study was on the list).
driver=${TEXVIEW_GL_DRIVER:-/usr/lib/x86_64-linux-gnu/dri/swrast_dri.so}
gl=1
case "${2-}" in
  render|gen-textures|gen-models|probe) gl=0 ;;
  bench)
    gl=0
    for arg in "$@"; do [ "$arg" = --gl ] && gl=1; done ;;
esac
if [ "$gl" = 1 ] && [ -f "$driver" ]; then
  # The preload comes before the sanitizer runtime in the link order; that is fine here.
  LD_PRELOAD="$driver${LD_PRELOAD:+:$LD_PRELOAD}"
  ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}verify_asan_link_order=0"
  export LD_PRELOAD ASAN_OPTIONS
fi
exec "$@"
