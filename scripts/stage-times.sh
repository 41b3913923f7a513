# Sourced by the end-to-end scripts: `stage_done NAME` records how long the
# stage that just ended took; `print_stage_times` lists them.
stage_start=$(date +%s)
timings=()
stage_done() {
  local now
  now=$(date +%s)
  timings+=("$1: $((now - stage_start)) s")
  stage_start=$now
}
print_stage_times() {
  local t
  for t in "${timings[@]}"; do echo "  $t"; done
}
