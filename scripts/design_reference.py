#!/usr/bin/env python3
"""Independent reference numbers for the dobc design-toolkit tests (tests/test_design_*.cpp,
tests/test_plant_maglev.cpp). Run with Debian's python3 (SciPy 1.10.1, NumPy 1.24.2):
    /usr/bin/python3 scripts/design_reference.py
Every number it prints that a test uses is copied into that test with a comment."""
import numpy as np, scipy, scipy.linalg as la
np.set_printoptions(precision=17)
print("scipy", scipy.__version__, "numpy", np.__version__)
Ms,Rc,Lc,Nc,Ap,Kb,Kf,g=1000.,10.,0.1,2000.,0.01,0.0015,9810.,9.81
Go=0.015; Fo=Ms*g; Bo=np.sqrt(Fo/Kf); Io=Bo*Go/Kb; Vo=Io*Rc
Leff=Lc+Kb*Nc*Ap/Go
A=np.array([[-Rc/Leff,-Kb*Nc*Ap*Io/(Go**2*Leff),0],[-2*Kf*Kb**2*Io/(Ms*Go**2),0,2*Kf*Kb**2*Io**2/(Ms*Go**3)],[0,-1,0]])
Bu=np.array([[1/Leff],[0],[0]]); Bd=np.array([[Kb*Nc*Ap*Io/(Go**2*Leff)],[0],[1]]); C=np.array([[0,0,1.]])
print("A",repr(A)); print("Io",Io,"Vo",Vo,"Leff",Leff)
Q=np.eye(3); R=np.array([[0.1]])
P=la.solve_continuous_are(A,Bu,Q,R); K=np.linalg.solve(R,Bu.T@P)
print("P maglev",repr(P)); print("K (u=-Kx)",repr(K)); Kx=-K
Acl=A+Bu@Kx; print("poly",repr(np.poly(Acl)), "eig", np.linalg.eigvals(Acl))
M=C@np.linalg.solve(Acl,Bu); Kd=-np.linalg.solve(M, C@np.linalg.solve(Acl,np.eye(3)))
print("Kd",repr(Kd))
print("Kd(Bd)",repr(-np.linalg.solve(M, C@np.linalg.solve(Acl,Bd))))
# LQR+I
Aa=np.block([[A,np.zeros((3,1))],[C,np.zeros((1,1))]]); Ba=np.vstack([Bu,[[0]]])
Qa=np.diag([1,1,1,1e9]); Pa=la.solve_continuous_are(Aa,Ba,Qa,R); Ka=np.linalg.solve(R,Ba.T@Pa)
print("Kaug Kx-conv", repr(-Ka)); print("Pa", repr(Pa))
# double integrator Q=I R=1: analytic P=[[sqrt3,1],[1,sqrt3]]
A2=np.array([[0,1.],[0,0]]); B2=np.array([[0],[1.]])
print("dblint P", repr(la.solve_continuous_are(A2,B2,np.eye(2),np.eye(1))))
# 4-state fixed random
rng=np.random.default_rng(12345)
A4=np.round(rng.standard_normal((4,4)),3); B4=np.round(rng.standard_normal((4,2)),3)
Q4=np.diag([1.,2.,3.,4.]); R4=np.array([[1.,0.2],[0.2,2.]])
P4=la.solve_continuous_are(A4,B4,Q4,R4)
print("A4",repr(A4)); print("B4",repr(B4)); print("eigA4",np.linalg.eigvals(A4))
print("P4",repr(P4)); print("K4",repr(np.linalg.solve(R4,B4.T@P4)))
# unstable system
Au=np.array([[1.,2.,0],[0,0.5,1],[-1,0,2]]); Bu3=np.array([[0],[0],[1.]])
Pu=la.solve_continuous_are(Au,Bu3,np.eye(3),np.array([[1.]]))
print("eigAu",np.linalg.eigvals(Au)); print("Pu",repr(Pu)); print("Ku",repr(Bu3.T@Pu))

# ---- Chapter 15 BTT missile, FITTED nominal point (parameters.md item b) ----
print('BTT')
a1,a2,a3,a4,a5=2.0595,271.5287,186.0611,1.4993,0.2710
b1,b2,b3,b4,b5=1.9757,42.0502,159.1773,0.7564,0.2424
wx,vt,g=413.539,1045.783,9.81; e1=e2=0.0; rJz=-0.95; rJy=0.95
A=np.array([[-a1-e1,e1*a4-a2,rJz*wx/57.3,e1*wx/57.3],[1,-a4,0,-wx/57.3],[rJy*wx/57.3,-e2*wx/57.3,-b1-e2,e2*b4-b2],[0,wx/57.3,1,-b4]])
Bu=np.array([[-e1*a5-a3,0],[-a5,0],[0,e2*b5-b3],[0,-b5]])
k=vt/(57.3*g); C=np.array([[0,0,0,-b4*k],[0,a4*k,0,0]]); Du=np.array([[0,-b5*k],[a5*k,0]])
Q=np.array([[0.0882,0.0128,0.0264,0.02],[0.0128,0.204,0.004,0.0088],[0.0264,0.004,0.018,0.0064],[0.02,0.0088,0.0064,1.5208]]); R=np.diag([2.,30.])
P=la.solve_continuous_are(A,Bu,Q,R); Kx=-np.linalg.solve(R,Bu.T@P); print("Kx",repr(Kx))
Acl=A+Bu@Kx; CK=(C+Du@Kx)@np.linalg.inv(Acl); M=CK@Bu-Du
Kdy=np.linalg.inv(M); Kdx=-Kdy@CK; print("Kdx",repr(Kdx)); print("Kdy",repr(Kdy))
print(np.poly(Acl))
