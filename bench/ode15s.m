% ode15s.m -- the Octave peer of bench/peers.py: Octave's ode15s on
% x' = A x + B u(t) of mrb's state-space export, u = 1 between two edges
% and 0 elsewhere (one input, a rectangular pulse), from x = 0, restarted
% at each edge, with the vector AbsTol and the constant sparse Jacobian A.
%
%   octave-cli -q bench/ode15s.m MAT OUT IDX RTOL ATOLQ ATOLV DT TEND EDGE1 EDGE2
%
% MAT is statespace.mat, IDX the comma-separated 1-based states to write,
% ATOLQ the absolute tolerance of the first half of x (the coordinates) and
% ATOLV that of the second (the velocities).  Outputs are at k * DT,
% k = 0 ... TEND / DT.  OUT gets one line, the seconds of the integration
% alone: not Octave's start-up, not loading MAT) and then one line per
% output time: t and the states IDX, in %.17g.
args = argv ();
if (numel (args) != 10)
  error ("usage: octave-cli -q ode15s.m MAT OUT IDX RTOL ATOLQ ATOLV DT TEND EDGE1 EDGE2");
endif
mat = args{1};  out = args{2};  idx = str2num (args{3});
p = cellfun (@str2double, args(4:10))(:)';
rtol = p(1);  atolq = p(2);  atolv = p(3);  dt = p(4);  tend = p(5);  edges = p(6:7);

s = load (mat, "A", "B");
A = s.A;  B = s.B;  clear s;
N = rows (A);  n = N / 2;
if (columns (B) != 1)
  error ("ode15s.m: the model has %d inputs; this peer integrates one pulse", columns (B));
endif

nt = round (tend / dt) + 1;
t = (0:nt - 1) * dt;                          % the same doubles as mrb's k * dt
ie = round (edges / dt) + 1;
if (any (abs (t(ie) - edges) > 1e-12))
  error ("ode15s.m: the edges of the pulse are not output times");
endif
bounds = [1, ie(1); ie(1), ie(2); ie(2), nt];
on = [0, 1, 0];

opts = odeset ("RelTol", rtol, "AbsTol", [atolq * ones(n, 1); atolv * ones(n, 1)],
               "Jacobian", A);
y = zeros (nt, numel (idx));
x = zeros (N, 1);
tic;
for k = 1:3
  a = bounds(k, 1);  b = bounds(k, 2);
  if (b - a < 2)
    error ("ode15s.m: a piece of fewer than 3 output times");   % ode15s would refine it
  endif
  bu = on(k) * B;
  f = @(tt, xx) A * xx + bu;
  [ts, xs] = ode15s (f, t(a:b), x, opts);
  if (numel (ts) != b - a + 1 || max (abs (ts(:)' - t(a:b))) > 1e-12)
    error ("ode15s.m: ode15s did not return the output times asked for");
  endif
  y(a:b, :) = xs(:, idx);
  x = xs(end, :)';
  clear xs;
endfor
secs = toc;

fid = fopen (out, "w");
fprintf (fid, "%.6f\n", secs);
fprintf (fid, [repmat("%.17g ", 1, numel (idx)), "%.17g\n"], [t(:), y]');
fclose (fid);
