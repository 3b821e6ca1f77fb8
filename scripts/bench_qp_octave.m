% Times Octave's qp on the QP that benchmarks/bench_mpc writes with --dump-octave FILE
% (one sample of the constrained 2 x 2 ball-mill DMC), for the ratio in docs/benchmarks.md:
%   ./build-bench/benchmarks/bench_mpc --dump-octave /tmp/dmc_qp.m
%   octave --no-gui -q scripts/bench_qp_octave.m /tmp/dmc_qp.m
args = argv();
if numel(args) < 1, error("usage: octave scripts/bench_qp_octave.m FILE"); end
run(args{1});
n = 2000;
[x, obj, info] = qp([], H, g, [], [], [], [], [], C, d);
t = zeros(5, 1);
for r = 1:5
  tic; for k = 1:n, x = qp([], H, g, [], [], [], [], [], C, d); end; t(r) = toc / n;
end
printf("Octave %s qp: %.1f us per solve (median of 5 x %d), info %d, %d active\n", version(), ...
       1e6 * median(t), n, info.info, sum(C * x - d > -1e-9));
