# The pinned CPU target of the campaign, to `source` before any DEM run whose beds should be the
# campaign's (`benchmarks/campaign_tranches.sh` runs every tranche under it):
#
#   source benchmarks/pinned_env.sh && sinkenv bench --slopes all --entry slow --workers 2 ...
#
# numba compiles the DEM kernels for the host CPU, and numpy and OpenBLAS pick kernels by CPU,
# so a bed built from one seed on two machine kinds is two beds. Pinned to x86-64-v3 (AVX2 +
# FMA), numpy's and OpenBLAS's AVX-512 kernels off, with a bed cache of its own, any such
# machine builds the same bed (docs/campaigns.md). NUMBA_CPU_FEATURES="": without it numba adds
# the host's features to the named CPU.
export NUMBA_CPU_NAME=x86-64-v3
export NUMBA_CPU_FEATURES=""
export OPENBLAS_CORETYPE=Haswell
export NPY_DISABLE_CPU_FEATURES="X86_V4 AVX512_ICL AVX512_SPR"
export SINKENV_CACHE_DIR="${HOME}/.cache/sinkenv-x86-64-v3"
