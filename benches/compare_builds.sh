#!/bin/bash
# Two builds of monge on the same inputs (issue 34's "before and after" check): wall seconds, CPU seconds and peak
# RSS of each command, the old and new binaries alternated run by run, medians of $RUNS runs per case. Inputs are
# generated with a fixed seed into $WORK (random points in the unit square and cube, Gaussian .npy densities as in
# tests/sqp_cli.rs); meshes come from data/.
#
# usage: benches/compare_builds.sh OLD_MONGE NEW_MONGE [RUNS] [CASE_PREFIX...]
#
# The cases cover every solver the architecture step moved code under: the triangulation (canonical storage order
# included), restricted cells through sdot, the three Newton linear solvers (Cholesky, CG, aggregation multigrid),
# quantize/remesh/register, SQP (direct and GMRES, the geometric multigrid), space-time (Solver A and the evolving
# solver with its dense coarsest level), VSEM and SEM.
#
# Figures: 2026-12-25, `bash benches/compare_builds.sh /tmp/monge-base /tmp/monge-head 5`, base = 45ac1e7 (main
# before the architecture step's restricted split, linear-algebra home, CLI-to-library moves, Hierarchy and file
# splits; it already has the triangulation's canonical storage order), head = 9fee37f (the step done); 2 shared
# cores, mostly quiet; medians of 5 alternated runs; seconds and MB (/usr/bin/time's resolution is 10 ms):
#
#   case                        wall_old  wall_new   change   cpu_old   cpu_new   change  rss_old  rss_new   change
#   triangulate_u1e5               0.360     0.370    +2.8%     0.560     0.580    +3.6%       67       66    -0.3%
#   triangulate_u1e6               3.250     3.320    +2.2%     5.300     5.270    -0.6%      613      613    -0.0%
#   quantize_torus                 3.000     3.010    +0.3%     3.450     3.420    -0.9%       58       58    -0.5%
#   remesh_spot_2k                 0.500     0.480    -4.0%     0.580     0.580    +0.0%       23       22    -6.7%
#   register_spot_15               0.250     0.280   +12.0%     0.290     0.310    +6.9%       13       12    -3.7%
#   sdot_square_50k_amg            0.810     0.800    -1.2%     0.840     0.840    +0.0%       90       90    +0.6%
#   sdot_square_3k_cholesky        0.030     0.040   +33.3%     0.030     0.030    +0.0%       14       14    +4.0%
#   sdot_cube_20k_cg               1.030     0.940    -8.7%     1.210     1.240    +2.5%       68       69    +0.8%
#   sqp_64_direct                  0.140     0.150    +7.1%     0.140     0.140    +0.0%       36       32    -9.9%
#   sqp_32_gmres                   0.130     0.120    -7.7%     0.130     0.120    -7.7%       15       13   -17.9%
#   spacetime_24_evolving          2.360     2.270    -3.8%     2.330     2.250    -3.4%       12       16   +28.0%
#   spacetime_32_bb                0.990     0.990    +0.0%     1.040     1.040    +0.0%       11       11    +3.4%
#   ball_spot_18k_vsem             0.140     0.140    +0.0%     0.140     0.130    -7.1%       14       15    +7.4%
#   sphere_brain_12k_sem           0.850     0.830    -2.4%     0.850     0.820    -3.5%       23       28   +22.3%
#   ball_spot_18k_vomt             0.350     0.360    +2.9%     0.350     0.350    +0.0%       14       15    +9.7%
#
# Rerun with 15 runs (the short cases): register_spot_15 0.200 -> 0.210 s wall, 0.31 -> 0.31 s CPU;
# sdot_square_3k_cholesky 0.030 -> 0.030; sqp_64_direct 0.120 -> 0.110; ball_spot_18k_vsem 0.130 -> 0.130. No case
# is slower by more than the timer's resolution. Peak RSS grew by 4-5 MB on sphere_brain_12k_sem (23 -> 28 MB) and
# spacetime_24_evolving (12 -> 16 MB). The storage order's own cost (issue 33's bit-identical tets, not this
# step's) is in compare_triangulation.sh's header.
#
# Earlier figures (the linear-algebra move alone, 9 cases): 2026-12-24, `bash benches/compare_linalg.sh
# /tmp/monge-before /tmp/monge-after 7`, before = main at
# 35db2f0, after = branch linalg at its third commit (pcg updates sequential below 16384 entries, DenseCholesky
# keeping L^T); 2 cores shared with other sessions' builds at load average 12-15, so single figures move by 10-20%
# from one run of the script to the next (wall and CPU alike): medians of 7 alternated runs, seconds.
#
#   case                        wall_old  wall_new   change   cpu_old   cpu_new   change
#   sdot_square_50k_amg            3.490     3.210    -8.0%     0.630     0.600    -4.8%
#   sdot_square_3k_cholesky        0.240     0.200   -16.7%     0.030     0.030    +0.0%
#   sdot_cube_20k_cg               5.680     5.750    +1.2%     1.230     1.180    -4.1%
#   sqp_64_direct                  0.410     0.400    -2.4%     0.090     0.090    +0.0%
#   sqp_32_gmres                   0.550     0.460   -16.4%     0.110     0.090   -18.2%
#   spacetime_24_evolving         11.030    13.480   +22.2%     1.810     2.200   +21.5%
#   spacetime_32_bb                5.340     5.150    -3.6%     0.920     0.910    -1.1%
#   ball_spot_18k_vsem             1.010     0.950    -5.9%     0.160     0.160    +0.0%
#   sphere_brain_12k_sem           4.360     4.940   +13.3%     0.690     0.780   +13.0%
#
# Repeated alone (7 alternated pairs each, CPU seconds, medians): sdot_square_50k_amg 0.61 -> 0.57 (9 pairs),
# sphere_brain_12k_sem 0.72 -> 0.73, spacetime_24_evolving 2.37 -> 2.72 (+15%, a real slowdown: `perf` puts 55%
# of that run in the coarsest-level DenseCholesky::new, whose index loops compile to slower code than the same
# loops inlined in poisson.rs did; see the branch's last commit).
set -u
OLD=$1; NEW=$2; RUNS=${3:-5}; shift 3 2>/dev/null || shift $#; ONLY=("$@")
WORK=${WORK:-/tmp/compare-builds}; D=$(cd "$(dirname "$0")/.." && pwd)/data
mkdir -p "$WORK"; cd "$WORK"
python3 - <<'PY'
import math, random, struct, os
def npy(path, n, cx, cy, s):
    if os.path.exists(path): return
    v = [0.05 + math.exp(-((((k % n) + .5) / n - cx) ** 2 + (((k // n) + .5) / n - cy) ** 2) / (2 * s * s)) for k in range(n * n)]
    h = "{'descr': '<f8', 'fortran_order': False, 'shape': (%d, %d), }" % (n, n)
    while (10 + len(h) + 1) % 16: h += ' '
    h += '\n'
    open(path, 'wb').write(b'\x93NUMPY\x01\x00' + struct.pack('<H', len(h)) + h.encode() + b''.join(struct.pack('<d', x) for x in v))
for n in (24, 32, 64): npy(f'a{n}.npy', n, .45, .5, .15); npy(f'b{n}.npy', n, .55, .5, .15)
r = random.Random(11)
for name, k, d in (('sq3k', 3000, 2), ('sq50k', 50000, 2), ('cube20k', 20000, 3), ('u1e5', 100000, 3),
                   ('u1e6', 1000000, 3)):
    if not os.path.exists(name + '.txt'):
        open(name + '.txt', 'w').write(''.join(' '.join(repr(r.random()) for _ in range(d)) + '\n' for _ in range(k)))
PY
CASES=(
  "triangulate_u1e5|triangulate u1e5.txt"
  "triangulate_u1e6|triangulate u1e6.txt"
  "quantize_torus|quantize --out q --force"
  "remesh_spot_2k|remesh --mesh $D/surfaces/spot.obj -n 2000 --out rm --force"
  "register_spot_15|register --mesh $D/surfaces/spot.obj --demo-angle 15 --out rg --force"
  "sdot_square_50k_amg|sdot --source builtin:square --target sq50k.txt --solver amg"
  "sdot_square_3k_cholesky|sdot --source builtin:square --target sq3k.txt --solver cholesky"
  "sdot_cube_20k_cg|sdot --source builtin:cube --target cube20k.txt --solver cg"
  "sqp_64_direct|sqp --from a64.npy --to b64.npy"
  "sqp_32_gmres|sqp --from a32.npy --to b32.npy --solver gmres"
  "spacetime_24_evolving|spacetime --from a24.npy --to b24.npy --frames 6"
  "spacetime_32_bb|spacetime --from a32.npy --to b32.npy --frames 8 --method bb --iterations 300"
  "ball_spot_18k_vsem|ball --mesh $D/tets/spot_18k.node"
  "sphere_brain_12k_sem|sphere --mesh $D/surfaces/brain_12k.obj"
  "ball_spot_18k_vomt|ball --mesh $D/tets/spot_18k.node --method vomt"
)
# wall seconds, CPU seconds (user + system) and peak RSS (MB) of one run
t() { /usr/bin/time -f "%e %U %S %M" -o time.t "$@" > /dev/null 2>&1 || echo "FAILED: $*" >&2; awk '{print $1, $2 + $3, $4 / 1024}' time.t; }
pct() { echo "($2 - $1) / $1 * 100" | bc -l; }
median() { sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }
printf "%-26s %9s %9s %8s %9s %9s %8s %8s %8s %8s\n" case wall_old wall_new change cpu_old cpu_new change \
  rss_old rss_new change
for c in "${CASES[@]}"; do
  name=${c%%|*}; args=${c#*|}
  if [ ${#ONLY[@]} -gt 0 ]; then
    keep=0; for p in "${ONLY[@]}"; do case $name in "$p"*) keep=1 ;; esac; done
    [ $keep = 1 ] || continue
  fi
  : > old.t; : > new.t
  for i in $(seq "$RUNS"); do
    t $OLD $args >> old.t
    t $NEW $args >> new.t
  done
  o=$(cut -d' ' -f1 old.t | median); n=$(cut -d' ' -f1 new.t | median)
  co=$(cut -d' ' -f2 old.t | median); cn=$(cut -d' ' -f2 new.t | median)
  ro=$(cut -d' ' -f3 old.t | median); rn=$(cut -d' ' -f3 new.t | median)
  printf "%-26s %9.3f %9.3f %+7.1f%% %9.3f %9.3f %+7.1f%% %8.0f %8.0f %+7.1f%%\n" "$name" "$o" "$n" "$(pct "$o" "$n")" \
    "$co" "$cn" "$(pct "$co" "$cn")" "$ro" "$rn" "$(pct "$ro" "$rn")"
done
