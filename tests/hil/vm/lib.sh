# Shared by prepare.sh and run-in-vm.sh (sourced, not run).
# shellcheck shell=bash

# The cache of the harness: the kernel (kernel/<package>_<version>/, kernel/current) and the
# built initramfs images (initramfs/<content hash>.cpio).
hil_cache_dir() {
  printf '%s\n' "${RTHS_HIL_CACHE:-$HOME/.cache/rths-hil}"
}

# hil_module_relpath MODULES_DEP NAME: the path of module NAME (dashes and underscores alike)
# relative to lib/modules/<release>; nothing if modules.dep has no such module.
hil_module_relpath() {
  local want=${2//-/_}
  awk -F: -v want="$want" '{
      n = $1; sub(/.*\//, "", n); sub(/\.ko(\.[a-z]+)?$/, "", n); gsub(/-/, "_", n)
      if (n == want) { print $1; exit } }' "$1"
}

# hil_module_closure MODULES_DEP NAME...: the relative paths of the named modules and of all
# their modules.dep dependencies, one a line, every dependency before the modules using it.
# Names that are not loadable modules are printed to stderr, and the function then fails.
hil_module_closure() {
  local dep_file=$1
  shift
  awk -v names="$*" '
    function base(p) { sub(/.*\//, "", p); sub(/\.ko(\.[a-z]+)?$/, "", p); gsub(/-/, "_", p); return p }
    function visit(m,   i, n, d) {
      if (m in seen) return
      seen[m] = 1
      n = split(deps[m], d, " ")
      for (i = 1; i <= n; i++) visit(d[i])
      print m
    }
    { m = $1; sub(/:$/, "", m); deps[m] = substr($0, length($1) + 2); path[base(m)] = m }
    END {
      n = split(names, want, " ")
      bad = 0
      for (i = 1; i <= n; i++) {
        w = want[i]; gsub(/-/, "_", w)
        if (!(w in path)) { print want[i] > "/dev/stderr"; bad = 1 }
      }
      if (bad) exit 1
      for (i = 1; i <= n; i++) { w = want[i]; gsub(/-/, "_", w); visit(path[w]) }
    }' FS=' ' "$dep_file"
}
