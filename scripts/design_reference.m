% Octave cross-check of the design-toolkit references (Octave 7.3.0, control 3.4.0 = SLICOT):
%   octave-cli -q scripts/design_reference.m
% See tests/test_design_lqr.cpp and tests/test_design_compensation.cpp for the numbers it printed.
pkg load control
format long
Ms=1000;Rc=10;Lc=0.1;Nc=2000;Ap=0.01;Kb=0.0015;Kf=9810;g=9.81;Go=0.015;
Fo=Ms*g;Bo=sqrt(Fo/Kf);Io=Bo*Go/Kb;Leff=Lc+Kb*Nc*Ap/Go;
A=[-Rc/Leff,-Kb*Nc*Ap*Io/(Go^2*Leff),0;-2*Kf*Kb^2*Io/(Ms*Go^2),0,2*Kf*Kb^2*Io^2/(Ms*Go^3);0,-1,0];
Bu=[1/Leff;0;0]; C=[0 0 1];
[K,P]=lqr(A,Bu,eye(3),0.1); Kx=-K
Acl=A+Bu*Kx; Kd=-inv(C*inv(Acl)*Bu)*C*inv(Acl)*eye(3)
Aa=[A zeros(3,1);C 0]; Ba=[Bu;0];
[Ka,Pa]=lqr(Aa,Ba,diag([1 1 1 1e9]),0.1); Kxa=-Ka
A4=[-1.424,1.264,-0.871,-0.259;-0.075,-0.741,-1.368,0.649;0.361,-1.953,2.347,0.968;-0.759,0.902,-0.467,-0.061];
B4=[0.789,-1.257;0.576,1.399;1.322,-0.3;0.903,-1.622];
[K4,P4]=lqr(A4,B4,diag([1 2 3 4]),[1 0.2;0.2 2]); K4
