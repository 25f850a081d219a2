"""A Rosenbrock-W step for the brake's stick band, measured against the library's DOPRI5.

Issue 17 asks for a stiffness-aware tangent integrator. This is the prototype that
decided against one (benchmarks/RESULTS.md, "Stiff tangent integrator"): ROS34PW2 (Rang &
Angermann 2005; order 3, embedded order 2, L-stable W-method, 4 stages, one 4 x 4 LU
per step) on the fundamental model's state over 30 squeal periods, step counts and
final-state errors against a DOPRI5 reference at rtol 1e-11, beside the library's
DOPRI5 at the same tolerance. Run: ``python benchmarks/stiff_prototype.py``.
"""
import math
import time

import numpy as np
from numba import njit
import brakelib
from brakelib.model import equations as E
from brakelib.dynamics import integrate as I

g = 4.3586652150845900e-1
A = np.array([[0,0,0,0],[8.7173304301691801e-1,0,0,0],[8.4457060015369423e-1,-1.1299064236484185e-1,0,0],[0,0,1,0]])
G = np.array([[0,0,0,0],[-8.7173304301691801e-1,0,0,0],[-9.0338057013044082e-1,5.4180672388095326e-2,0,0],[2.4212380706095346e-1,-1.2232505839045147,5.4526025533510214e-1,0]])
B = np.array([2.4212380706095346e-1, -1.2232505839045147, 1.5452602553351020, 4.3586652150845900e-1])
BH = np.array([3.7810903145819369e-1, -9.6042292212423178e-2, 0.5, 2.1793326075422950e-1])
print("sum b", B.sum(), BH.sum())
# order conditions (Hairer-Wanner IV.7, W-method free of J): b.alpha etc
al = A.sum(1); be = (A+G).sum(1)
print("b.beta=1/2-g:", B@ be, 0.5-g, " b.al^2=1/3:", B@al**2, " b.(A+G)beta:", B@((A+G)@be), 1/6-g+g*g)

@njit(cache=False)
def lu4(M, piv, n):
    for k in range(n):
        p = k; mx = abs(M[k,k])
        for i in range(k+1,n):
            if abs(M[i,k])>mx: mx=abs(M[i,k]); p=i
        piv[k]=p
        if p!=k:
            for j in range(n):
                t=M[k,j]; M[k,j]=M[p,j]; M[p,j]=t
        d = M[k,k]
        for i in range(k+1,n):
            M[i,k]/=d
            f=M[i,k]
            for j in range(k+1,n):
                M[i,j]-=f*M[k,j]

@njit(cache=False)
def solve4(M, piv, n, b):
    for k in range(n):
        p=piv[k]
        if p!=k:
            t=b[k]; b[k]=b[p]; b[p]=t
    for i in range(n):
        s=b[i]
        for j in range(i): s-=M[i,j]*b[j]
        b[i]=s
    for i in range(n-1,-1,-1):
        s=b[i]
        for j in range(i+1,n): s-=M[i,j]*b[j]
        b[i]=s/M[i,i]

@njit(cache=False)
def ros_run(y, p, t_end, rtol, atol, A, G, B, BH, g, usej):
    n=4
    J=np.zeros((n,n)); M=np.zeros((n,n)); piv=np.zeros(n,np.int64)
    K=np.zeros((4,n)); tmp=np.zeros(n); f=np.zeros(n); y1=np.zeros(n); v=np.zeros(n)
    t=0.0; h=1e-4; steps=0; rej=0; old=1e-4
    while t<t_end:
        if t+h>t_end: h=t_end-t
        E.jac(y,p,J)
        if not usej: J[:,:]=0.0
        for i in range(n):
            for j in range(n):
                M[i,j]=(1.0 if i==j else 0.0)-h*g*J[i,j]
        lu4(M,piv,n)
        for s in range(4):
            for i in range(n):
                acc=y[i]
                for j in range(s): acc+=A[s,j]*K[j,i]
                tmp[i]=acc
                acc2=0.0
                for j in range(s): acc2+=G[s,j]*K[j,i]
                v[i]=acc2
            E.rhs(tmp,p,f)
            for i in range(n):
                acc=0.0
                for j in range(n): acc+=J[i,j]*v[j]
                K[s,i]=h*(f[i]+acc)
            solve4(M,piv,n,K[s])
        err=0.0
        for i in range(n):
            a=0.0; e=0.0
            for s in range(4):
                a+=B[s]*K[s,i]; e+=(B[s]-BH[s])*K[s,i]
            y1[i]=y[i]+a
            sc=atol+rtol*max(abs(y[i]),abs(y1[i]))
            err+=(e/sc)**2
        err=math.sqrt(err/n)
        if err<=1.0:
            t+=h; steps+=1
            for i in range(n): y[i]=y1[i]
            fac=max(0.2,min(6.0, 0.9*err**(-1/3.0)*(old/max(err,1e-10))**0.0))
            h*=fac; old=max(err,1e-4)
        else:
            rej+=1
            h*=max(0.2,0.9*err**(-1/3.0))
    return steps, rej

@njit(cache=False)
def dop_run(y,p,t_end,rtol,atol,hmin):
    n=4
    ws=np.zeros((I.WS_ROWS,n)); J=np.zeros((n,n))
    I.init_workspace(E.rhs,E.jac,n,0,y,p,ws,J)
    t=0.0; h=1e-4; steps=0
    while t<t_end:
        if t+h>t_end: h=t_end-t
        ht,hn=I._dopri_step(E.rhs,E.jac,n,0,y,p,h,rtol,atol,hmin,ws,J,False)
        t+=ht; h=hn; steps+=1
    return steps

f=brakelib.fundamental(mu_s=0.85); s=f.as_system()
p=s.p; y0=s.y0.copy()
T=s.time_scale*30
for rt in (3e-5,1e-7):
    atol=s.atol*rt/s.rtol
    ya=y0.copy(); t0=time.time(); st=dop_run(ya,p,T,rt,atol,1e-14); td=time.time()-t0
    yb=y0.copy(); t0=time.time(); sr=ros_run(yb,p,T,rt,atol,A,G,B,BH,g,True); tr=time.time()-t0
    yr=y0.copy(); dop_run(yr,p,T,1e-11,s.atol*1e-5,1e-16)
    print(rt,"dopri steps",st,"err",np.abs(ya-yr).max(), td, " ros steps",sr,"err",np.abs(yb-yr).max(), tr)
