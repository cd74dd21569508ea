"""Cramér-Rao bound on the relative SD of u_norm for a MACC reach sampled at 200 Hz with
0.3 mm white noise along the movement, over 0.15 T of rest each side: the best any unbiased
estimator of (u_norm, t0, T, L, start) can do from the positions (bench/RESULTS.md).
Run: /usr/bin/python3 bench/macc_crb.py"""
import numpy as np
def macc_x(L,T,u,s):
    out=np.zeros_like(s)
    uT3=u*T**3; ex=uT3-24*L; t1=T/2*(1-np.sqrt(ex/uT3)); c0=-24*u*L/(ex+np.sqrt(uT3*ex))
    for i,si in enumerate(s):
        if si<=0: continue
        if si>=T: out[i]=L; continue
        sec = si>=T/2; mm = T-si if sec else si
        if mm<t1: x=u*mm**3/6
        else:
            h=mm-t1; x=u*t1**3/6+u*t1**2/2*h+u*t1*h*h/2+c0*h**3/6
        out[i]= L-x if sec else x
    return out
def crb(L,T,un,sigma=0.0003,rate=200):
    t=np.arange(-0.15*T, 1.15*T, 1/rate)
    def model(p):
        un_,t0,T_,L_,s=p; return s+macc_x(L_,T_,un_*L_/T_**3,t-t0)
    p=np.array([un,0.0,T,L,0.0]); J=[]
    for k in range(5):
        h=1e-6*max(1,abs(p[k])); a=p.copy(); b=p.copy(); a[k]+=h; b[k]-=h
        J.append((model(a)-model(b))/(2*h))
    J=np.array(J).T; F=J.T@J/sigma**2; C=np.linalg.inv(F)
    return np.sqrt(C[0,0])/un
for L,T in [(0.05,0.8),(0.05,0.3),(0.15,0.55),(0.25,0.3),(0.25,0.8)]:
    for un in [34,47,60]:
        print('L %.2f T %.2f u_norm %d: CRB SD of u_norm %.1f%%' % (L,T,un,100*crb(L,T,un)))
