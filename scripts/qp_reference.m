% Reference solutions of random strictly convex QPs by Octave's qp, for tests/test_qp.cpp.
%   min 1/2 x'Hx + g'x  s.t.  C x <= d
% Run from the repository root:  octave --no-gui -q scripts/qp_reference.m
% Writes tests/data/qp_octave_cases.txt, one case per block:
%   case <k> <n> <m> <info>        (info: Octave's info.info, 0 = solved, 6 = infeasible)
%   H <n*n numbers, row-major>
%   g <n numbers>
%   C <m*n numbers, row-major>
%   d <m numbers>
%   x <n numbers>                  (Octave's solution; absent for infeasible cases)
%   active <number of constraints with C_i x - d_i > -1e-9>
% Feasible cases are kept only if at least one constraint is active at the solution.
rand("state", 20261216); randn("state", 20261216);
f = fopen("tests/data/qp_octave_cases.txt", "w");
fprintf(f, "# written by scripts/qp_reference.m (Octave %s qp); do not edit\n", version());
k = 0; kept = 0;
function put(f, name, M)
  M = M.';  % row-major
  fprintf(f, "%s", name); fprintf(f, " %.17g", M(:)); fprintf(f, "\n");
end
while kept < 60
  k = k + 1;
  n = 2 + mod(k, 7);                 % 2 .. 8 variables
  m = 1 + mod(3 * k, 3 * n);         % 1 .. 3n constraints
  A = randn(n); H = A' * A + 0.5 * eye(n); H = (H + H') / 2;
  C = randn(m, n); xf = randn(n, 1);
  d = C * xf + rand(m, 1);           % xf strictly feasible
  g = 5 * randn(n, 1);
  [x, obj, info] = qp([], H, g, [], [], [], [], [], C, d);
  na = sum(C * x - d > -1e-9);
  if info.info != 0 || na == 0, continue; end
  kept = kept + 1;
  fprintf(f, "case %d %d %d %d\n", kept, n, m, info.info);
  put(f, "H", H); put(f, "g", g); put(f, "C", C); put(f, "d", d); put(f, "x", x);
  fprintf(f, "active %d\n", na);
end
% infeasible: c'x <= -1 together with -c'x <= -1 (c'x >= 1), plus random rows
for j = 1:6
  n = 2 + mod(j, 4); m = 2 + j;
  A = randn(n); H = A' * A + 0.5 * eye(n); H = (H + H') / 2;
  C = randn(m, n); d = C * randn(n, 1) + rand(m, 1);
  c = randn(1, n); C(1, :) = c; d(1) = -1; C(2, :) = -c; d(2) = -1;
  g = randn(n, 1);
  [x, obj, info] = qp([], H, g, [], [], [], [], [], C, d);
  kept = kept + 1;
  fprintf(f, "case %d %d %d %d\n", kept, n, m, info.info);
  put(f, "H", H); put(f, "g", g); put(f, "C", C); put(f, "d", d);
  fprintf(f, "active 0\n");
end
fclose(f);
printf("wrote %d cases (%d draws)\n", kept, k);
