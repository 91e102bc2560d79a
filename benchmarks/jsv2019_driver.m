% Headless driver of the JSV 2019 axial-torsional drill-string code (Aarsnes and van de Wouw,
% "Axial and torsional self-excited vibrations of a distributed drill-string", J. Sound Vib. 2019;
% MIT-licensed MATLAB code github.com/ulfjakob/AxialTorsionalDrillString, folder Coupled/).
%
%   octave -q --no-gui --no-window-system benchmarks/jsv2019_driver.m CODE_DIR RPM CELLS DURATION OUT.csv
%
% CODE_DIR holds their Coupled/ files (parameters.m, waveStep_transportBRI.m); this file contains none
% of their code: it calls their parameters() and waveStep_transportBRI() in a loop, as their MAIN.m
% does, without its figures. RPM sets their omega0 (rad/s = RPM*2*pi/60), CELLS their p.P; the rest is
% their parameters() as published (one 2000 m section, no gravity, ka = kt = 1 1/s, Mb = 0, imposed top
% speeds V0 = 30 m/h and omega0, N = 4 blades). The quantities their parameters() derives from omega0
% and P (the bit-law CFL bound omegaMAX, the delay grid Pl, the nominal depth of cut dNom, the delay
% tN, the ROP/RPM ratio R) are recomputed here with their formulas. The initial state is the steady
% drilling state (not their MAIN.m's, which is far from it: its mean weight on bit then creeps to the
% steady one with a time constant of 10-30 s), kicked by the top drive turning 10 % faster for the
% first 0.3 s; our FMU's comparison (benchmarks/bench_jsv2019.py) starts and is kicked the same way.
%
% OUT.csv gets one row per communication step (their p.dt = 3 ms), after a header line:
%   t [s], bit_velocity [m/s], bit_angular_velocity [rad/s], depth_of_cut [m] (N blades, their d),
%   bit_contact [-] (their ga = 1 - y(2)), bit_force_law [N] (K_a d + W_f ga, the law's cutting plus
%   contact force, without the stick correction), bit_torque_law [N m] (K_t d + T_f W_f ga),
%   bit_force [N] (A E h in the last cell), bit_torque [N m] (J G phi' in the last cell),
%   top_force [N] (A E h in the first cell: the hook load's dynamic part, compression positive),
%   top_torque [N m] (J G phi' in the first cell).

args = argv();
if numel(args) ~= 5
  error('usage: jsv2019_driver.m CODE_DIR RPM CELLS DURATION OUT.csv (got %d arguments)', numel(args));
end
addpath(args{1});
rpm = str2double(args{2});
cells = round(str2double(args{3}));
duration = str2double(args{4});
out = args{5};

p = parameters();
p.omega0 = rpm / 60 * 2 * pi;
p.P = cells;
% Their derived quantities, recomputed for this omega0 and P with the formulas of their parameters().
p.dNom = (2 * pi) * p.V0 / (p.omega0 * p.N);
p.tN = 2 * pi / (p.N * p.omega0);
p.R = p.V0 / p.omega0;
p.x = linspace(0, p.L, p.P);
inner_dt = p.dt / ceil(p.dt / (p.L / p.P / max(p.c_a, p.c_t) * .99));
p.omegaMAX = p.omega0 * 5;
p.Pl = floor(1 / (inner_dt * p.omegaMAX));

P = p.P;
% The steady drilling state at the top speeds (V0, omega0) on a cell-centred grid: the bit cuts
% d0 = 2 pi V0/omega0 per revolution in full contact (g = 1); the strains fall linearly from the top
% by the viscous drag of the string moving at V0 (their invariants lose dt*ka*(alpha + beta) per
% step: d(alpha)/dt = -2 ka V0 in steady state, so c^2 h' = -2 ka V0) down to the bit's force.
xc = ((1:P).' - 0.5) * p.L / P;
d0 = 2 * pi * p.V0 / p.omega0;
h0 = (p.K_a * d0 + p.Wf) / (p.Ap * p.E) + 2 * p.ka * p.V0 * p.rho / p.E * (p.L - xc);
f0 = (p.K_t * d0 + p.Tf * p.Wf) / (p.Jp * p.G) + 2 * p.kt * p.omega0 * p.rho / p.G * (p.L - xc);
l0 = (1:p.Pl).' / p.Pl * d0 / p.N;
x = [h0; ones(P, 1) * p.V0; f0; ones(P, 1) * p.omega0; l0];
% The kick that starts the vibration: the top drive turns at (1 + kick) omega0 for the first kick_time.
kick = 0.1;
kick_time = 0.3;
omega0 = p.omega0;

steps = round(duration / p.dt);
record = zeros(steps, 11);
u.wb = 0;
u.tb = 0;
u.obEst = p.omega0;
for k = 1:steps
  p.omega0 = omega0 * (1 + kick * ((k - 1) * p.dt < kick_time));
  [x, y] = waveStep_transportBRI(p, x, u);
  x = x(:);
  ga = 1 - y(2);
  d = y(1);
  record(k, :) = [k * p.dt, x(2 * P), x(4 * P), d, ga, p.K_a * d + p.Wf * ga, ...
                  p.K_t * d + p.Tf * p.Wf * ga, p.Ap * p.E * x(P), p.Jp * p.G * x(3 * P), ...
                  p.Ap * p.E * x(1), p.Jp * p.G * x(2 * P + 1)];
end

fid = fopen(out, 'w');
fprintf(fid, ['# JSV 2019 Coupled/ (ulfjakob/AxialTorsionalDrillString), rpm=%g cells=%d Pl=%d ' ...
              'dt_inner=%.6g s dt=%g s, Octave %s\n'], rpm, P, p.Pl, inner_dt, p.dt, OCTAVE_VERSION);
fprintf(fid, ['t,bit_velocity,bit_angular_velocity,depth_of_cut,bit_contact,bit_force_law,' ...
              'bit_torque_law,bit_force,bit_torque,top_force,top_torque\n']);
fprintf(fid, '%.6f,%.9e,%.9e,%.9e,%.9e,%.9e,%.9e,%.9e,%.9e,%.9e,%.9e\n', record.');
fclose(fid);
