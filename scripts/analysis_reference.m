% Octave references for tests/test_analysis_margins.cpp (issue 30: loop analysis):
%   octave-cli -q scripts/analysis_reference.m
% (Octave 7.3.0, control 3.4.0). Every loop is built here independently of dobc, from the same
% parameters: the plant, the controller written out from its equations (the sampled ESO's
% current-estimator gain by acker(), the FD-DOB's first-order hold by expm), L = -K P,
% S = 1/(1+L), T = L/(1+L). Printed per case: margin(L) = [gm, pm, w_gm, w_pm], the delay
% margin pm*pi/180/w_pm, norm(., Inf, 1e-10) of S, T, K*S, P*S (the default tolerance of norm
% is loose: 2.3e-4 low on C4; 1e-12 fails on C8, giving 1 = |S(inf)|). A cross-check of margin() with
% fzero on the frequency response (freqresp) is printed beside it (the "fz" line). Loops with a
% continuous delay (which Octave's ss cannot hold) use fzero / fminbnd on the explicit
% frequency response only.
pkg load control
format long
warning('off', 'all');

function K = adrc_controller(n, b0, wc, wo, Ts, euler)
  % the ESO (2.29) of order n (n + 1 states) with the bandwidth law; u = M z_k
  A = diag(ones(n, 1), 1); B = zeros(n + 1, 1); B(n) = b0; C = [1, zeros(1, n)];
  beta = zeros(n + 1, 1);
  for i = 1:n + 1
    beta(i) = nchoosek(n + 1, i) * wo^i;
  end
  if n == 2
    M = [-wc^2 / b0, -2 * wc / b0, -1 / b0];
  else
    M = [-wc / b0, -1 / b0];
  end
  if Ts == 0
    K = ss(A - beta * C + B * M, beta, M, 0);
    return
  end
  if euler
    F = eye(n + 1) + Ts * (A - beta * C); G = Ts * B; H = Ts * beta;
  else
    sysd = c2d(ss(A, B, C, 0), Ts, 'zoh');
    [Ad, Bd] = ssdata(sysd);
    Lc = acker(Ad', (C * Ad)', exp(-wo * Ts) * ones(n + 1, 1))';
    F = (eye(n + 1) - Lc * C) * Ad; G = (eye(n + 1) - Lc * C) * Bd; H = Lc;
  end
  % state [z_{k-1}; u_{k-1}]: z_k = F z + G u_prev + H y, u_k = M z_k
  K = ss([F, G; M * F, M * G], [H; M * H], [M * F, M * G], M * H, Ts);
end

function P = sampled_plant(Pc, Ts, m)
  P = c2d(ss(Pc), Ts, 'zoh');
  if m > 0
    P = P * tf(1, [1, zeros(1, m)], Ts);
  end
end

function [gm, pm, wgm, wpm] = margins_fz(L, wlo, whi)
  % the margins from Octave's freqresp on a logarithmic grid (4000 points), crossings refined
  % by fzero: |L| = 1 (smallest 180 + arg L), Im L = 0 with Re L in [-1, 0) (smallest 1/|L|)
  w = logspace(log10(wlo), log10(whi), 4000);
  Lw = squeeze(freqresp(L, w)).';
  f = @(x) abs(squeeze(freqresp(L, x))) - 1;
  g = @(x) imag(squeeze(freqresp(L, x)));
  pm = Inf; wpm = NaN; gm = Inf; wgm = NaN;
  for i = 1:numel(w) - 1
    if (abs(Lw(i)) > 1) != (abs(Lw(i + 1)) > 1)
      x = fzero(f, [w(i), w(i + 1)], optimset('TolX', 1e-14));
      p = 180 + angle(squeeze(freqresp(L, x))) * 180 / pi;
      if p < pm, pm = p; wpm = x; end
    end
    if (imag(Lw(i)) > 0) != (imag(Lw(i + 1)) > 0) && (real(Lw(i)) < 0 || real(Lw(i + 1)) < 0)
      x = fzero(g, [w(i), w(i + 1)], optimset('TolX', 1e-14));
      l = squeeze(freqresp(L, x));
      if real(l) < 0 && real(l) >= -1 && 1 / abs(l) < gm, gm = 1 / abs(l); wgm = x; end
    end
  end
  Ts = get(L, 'Ts');
  if Ts > 0
    l = squeeze(freqresp(L, pi / Ts));
    if real(l) < 0 && real(l) >= -1 && 1 / abs(l) < gm, gm = 1 / abs(l); wgm = pi / Ts; end
  end
end

function report(name, L, K, P, wlo, whi)
  [gm, pm, wgm, wpm] = margins_fz(L, wlo, whi);
  S = feedback(ss(1, 'Ts', get(L, 'Ts')), L);  % 1/(1+L): static 1 with the sample time of L
  T = feedback(L, 1);
  KS = feedback(K, P, +1);  % u = K (y + n), y = P u
  PS = feedback(P, K, +1);  % y = P (d + u), u = K y
  printf('%s fz      %.15g %.15g %.15g %.15g dm %.15g\n', name, gm, pm, wgm, wpm, pm * pi / 180 / wpm);
  printf('%s norms   %.15g %.15g %.15g %.15g\n', name, norm(S, Inf, 1e-10), norm(T, Inf, 1e-10), norm(KS, Inf, 1e-10), norm(PS, Inf, 1e-10));
  [mag, pha] = bode(L, [1, 10, 100]);  % Bode points of L (dB, degrees)
  printf('%s bode    %.15g %.15g %.15g %.15g %.15g %.15g\n', name, 20 * log10(squeeze(mag)), squeeze(pha));
  [gm2, pm2, wgm2, wpm2] = margin(L);  % Octave's own margin (polynomial roots): where it works
  printf('%s margin  %.15g %.15g %.15g %.15g\n', name, gm2, pm2, wgm2, wpm2);
end

% ---- C1..C3: ADRC N = 2 (b0 = 0.5, wc = 10), plant 0.5/s^2, exact-ZOH ESO ------------------
Pc = tf(0.5, [1, 0, 0]);
for c = {{'C1', 40, 1e-3, 0}, {'C2', 40, 1e-3, 2}, {'C3', 200, 1e-3, 3}}
  a = c{1};
  K = adrc_controller(2, 0.5, 10, a{2}, a{3}, false); P = sampled_plant(Pc, a{3}, a{4});
  report(a{1}, -K * P, K, P, 1e-2, pi / a{3});
end
% ---- C4: ADRC N = 1 forward Euler (b0 = 2, wc = 5, wo = 30, Ts = 0.01), plant 2/(s+1) -------
Pc1 = tf(2, [1, 1]);
K = adrc_controller(1, 2, 5, 30, 0.01, true); P = sampled_plant(Pc1, 0.01, 0);
report('C4', -K * P, K, P, 1e-2, pi / 0.01);
% ---- C5: ADRC N = 1 exact ZOH, one sample of delay --------------------------------------------
K = adrc_controller(1, 2, 5, 30, 0.01, false); P = sampled_plant(Pc1, 0.01, 1);
report('C5', -K * P, K, P, 1e-2, pi / 0.01);
% ---- C6: continuous ADRC N = 2, plant 0.5/(s^2 + 0.4 s + 1) --------------------------------
Pm = tf(0.5, [1, 0.4, 1]);
K = adrc_controller(2, 0.5, 10, 40, 0, false);
report('C6', -K * Pm, K, ss(Pm), 1e-2, 1e5);
% ---- C7: C6 with an input delay of 0.01 s (explicit frequency response) --------------------
th = 0.01;
Lf = @(w) -squeeze(freqresp(K * Pm, w)) .* exp(-1i * w * th);
wc = fzero(@(w) abs(Lf(w)) - 1, [5, 100]);
pm = 180 + angle(Lf(wc)) * 180 / pi;
wp = fzero(@(w) imag(Lf(w)), [40, 200]);
gm = 1 / abs(Lf(wp));
Sf = @(w) 1 ./ abs(1 + Lf(w));
[wsp, sneg] = fminbnd(@(w) -Sf(w), 10, 200);
printf('C7 margin  %.15g %.15g %.15g %.15g dm %.15g\n', gm, pm, wp, wc, pm * pi / 180 / wc);
printf('C7 norms   %.15g\n', -sneg);
% ---- C8, C9: continuous FD-DOB, Gn = 2/(s^2+3s+2), Q = 1/(0.05 s + 1)^2, u_b = -3 (y - r) ---
s = tf('s');
Gn = 2 / (s^2 + 3 * s + 2); Q = 1 / (0.05 * s + 1)^2;
Kfd = minreal(-(3 + Q / Gn) / (1 - Q));
report('C8', minreal(-Kfd * Gn), Kfd, Gn, 1e-2, 1e5);
Gp = 2.5 / (s^2 + 2 * s + 2);
report('C9', minreal(-Kfd * Gp), Kfd, Gp, 1e-2, 1e5);
% ---- C10: sampled FD-DOB (Ts = 5 ms), Gn = P = 2/(s^2+3s+2), delay 10 ms (2 samples) -------
Ts = 0.005; m = 2;
[Ay, By, Cy, Dy] = ssdata(ss(minreal(Q / Gn)));  % Q Gn^-1: y path (first-order hold)
[Au, Bu, Cu, Du] = ssdata(ss(Q));                % Q: u path (ZOH, delayed by m samples)
ny = rows(Ay); nu = rows(Au);
E = expm([Ay * Ts, By * Ts, zeros(ny, 1); zeros(1, ny + 1), 1; zeros(1, ny + 2)]);
Phy = E(1:ny, 1:ny); Gam = E(1:ny, ny + 1); Lam = E(1:ny, ny + 2);
Eu = expm([Au * Ts, Bu * Ts; zeros(1, nu + 1)]);
Phu = Eu(1:nu, 1:nu); Gu = Eu(1:nu, nu + 1);
% observer state [z_y; z_u; y_prev; line u_{k-1} .. u_{k-m}] with inputs [u_{k-1}; y_k]:
%   z_y+ = Phy z_y + (Gam - Lam) y_prev + Lam y,  z_u+ = Phu z_u + Gu u_{k-m}
%   d_hat = Cy z_y+ + Dy y - Cu z_u+;  controller u_k = -3 y_k - d_hat_k, fed back as u_{k-1}
nO = ny + nu + 1 + m;
Ao = zeros(nO); Bo = zeros(nO, 2);
Ao(1:ny, 1:ny) = Phy; Ao(1:ny, ny + nu + 1) = Gam - Lam; Bo(1:ny, 2) = Lam;
Ao(ny + 1:ny + nu, ny + 1:ny + nu) = Phu; Ao(ny + 1:ny + nu, nO) = Gu;
Bo(ny + nu + 1, 2) = 1;
Bo(ny + nu + 2, 1) = 1;
for i = 2:m
  Ao(ny + nu + 1 + i, ny + nu + i) = 1;
end
Ed = [Cy, -Cu, zeros(1, 1 + m)];
Co = Ed * Ao; Do = Ed * Bo + [0, Dy];
% u = -3 y - (Co x + Do [u_prev; y]); state [x; u_prev]
Ak = [Ao, Bo(:, 1); -Co, -Do(1)]; Bk = [Bo(:, 2); -3 - Do(2)];
Ck = [-Co, -Do(1)]; Dk = -3 - Do(2);
Kd10 = ss(Ak, Bk, Ck, Dk, Ts);
P10 = sampled_plant(Gn, Ts, m);
report('C10', -Kd10 * P10, Kd10, P10, 1e-2, pi / Ts);
% ---- C11: the robust-stability number ||W T||inf of C8 with W = 0.5 (s + 1)/(0.05 s + 1) ----
W = 0.5 * (s + 1) / (0.05 * s + 1);
printf('C11 wt     %.15g\n', norm(W * feedback(minreal(-Kfd * Gn), 1), Inf, 1e-10));
% ---- C12: loop-at-a-time (two inputs), the continuous LinearDo DOBC of a 2x2 plant ----------
% x' = A x + u + d (B_u = B_d = I, full state measured), the DO (2.22) d_hat = z + Lg x,
% z' = -Lg (z + Lg x) - Lg (A x + u), the baseline u = K x and u = K x - d_hat (K_d = -I):
% substituting u, z' = -Lg (A + K) x, so the controller u = Kc x is two integrators.
% Loop i is broken at input i with the other loop closed (positive feedback of the command
% into the applied input: u = Kc y is the sign the controller computes): L_i = -H(i, i).
A12 = [-1, 0.5; 0.3, -2]; Lg = diag([5, 8]); K12 = [-4, -1; -0.5, -3];
Kc = ss(zeros(2), -Lg * (A12 + K12), -eye(2), K12 - Lg);
P12 = ss(A12, eye(2), eye(2), zeros(2));
G12 = Kc * P12;
KS12 = feedback(Kc, P12, +1);  % (I - Kc P)^-1 Kc: noise on y to u
PS12 = feedback(P12, Kc, +1);  % (I - P Kc)^-1 P: input disturbance to y
for i = 1:2
  j = 3 - i;
  H = feedback(G12, 1, j, j, +1);
  Li = -H(i, i);
  [gm, pm, wgm, wpm] = margins_fz(Li, 1e-3, 1e4);
  printf('C12 L%d fz   %.15g %.15g %.15g %.15g dm %.15g\n', i, gm, pm, wgm, wpm, pm * pi / 180 / wpm);
  [gm2, pm2, wgm2, wpm2] = margin(Li);
  printf('C12 L%d margin %.15g %.15g %.15g %.15g\n', i, gm2, pm2, wgm2, wpm2);
  printf('C12 L%d norms %.15g %.15g %.15g %.15g\n', i, norm(feedback(ss(1), Li), Inf, 1e-10), norm(feedback(Li, 1), Inf, 1e-10), norm(KS12(i, i), Inf, 1e-10), norm(PS12(i, i), Inf, 1e-10));
  [mag, pha] = bode(Li, [1, 10, 100]);
  printf('C12 L%d bode  %.15g %.15g %.15g %.15g %.15g %.15g\n', i, 20 * log10(squeeze(mag)), squeeze(pha));
end
% ---- C13: the FD-DOB's smallest lambda (Chapter 2) against an unmodelled delay tau = 0.1 s -----
% G_n of (2.10), Q = 1/(lambda s + 1), no baseline: T = Q, the weight W = 2.2 tau s/(tau s + 1)
% covers e^{-tau s} - 1; ||W Q||inf = 2.2 tau/(lambda + tau) (at w = 1/sqrt(tau lambda)), so
% the smallest lambda with ||W Q||inf < 1 is 1.2 tau. Printed: the bound's margin
% min |W| - |e^{-j w tau} - 1| on a grid, and ||W Q||inf at lambda = 0.12 by norm().
tau = 0.1; W13 = 2.2 * tau * s / (tau * s + 1);
w = logspace(-3, 4, 20000);
printf('C13 bound  %.15g\n', min(abs(squeeze(freqresp(W13, w))).' - abs(exp(-1i * w * tau) - 1)));
printf('C13 wq     %.15g\n', norm(W13 / (0.12 * s + 1), Inf, 1e-10));
