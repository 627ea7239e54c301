# Sourced by test.sh and demo.sh, from the checkout's top folder: compile through ccache when it is
# installed (setup.sh installs it), in every tree, the nested ones too (CMake reads
# CMAKE_CXX_COMPILER_LAUNCHER from the environment). Paths under the checkout are hashed relative
# to it, so a clone in another folder hits what an earlier clone compiled. Nothing needs ccache.
if command -v ccache >/dev/null; then
  export CMAKE_CXX_COMPILER_LAUNCHER=ccache
  export CCACHE_BASEDIR="$PWD" CCACHE_NOHASHDIR=1
  export CCACHE_SLOPPINESS=include_file_mtime,include_file_ctime,time_macros,pch_defines
fi
