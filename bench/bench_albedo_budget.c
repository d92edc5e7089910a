/* bench_albedo_budget.c — where the interpolant's reflection albedo goes at each measured θi of a
 * Mountain folder (r_*.txt with params.json, as gen_mountain writes them): the exact
 * model's albedo (gn_walter_albedo) against gn_interp_albedo; data, model and interpolant on
 * the samples' own quadrature (Σ w·f·|cos θo|); and model against the vertex lobes beyond
 * θo 82.5° and 85° (a 400 × 3600 midpoint grid in cos θo, φo). A diagnosis tool of the
 * grazing fill (interp/hole.c): `bench_albedo_budget DIR`, about a minute. Scratch
 * style kept compact on purpose. */
#include "internal.h"
#include "fit.h"
#include "bsdf.h"
#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
double gn_ip_eval_fwd(const gn_interp *ip, const double iu[3], const double ou[3]);
static double jnum(const char *js, const char *key, double def){char pat[64];snprintf(pat,sizeof pat,"\"%s\"",key);const char*p=strstr(js,pat);if(!p)return def;p=strchr(p+strlen(pat),':');return p?strtod(p+1,NULL):def;}
static int cmps(const void*a,const void*b){return strcmp(*(char*const*)a,*(char*const*)b);}
/* DSF of vertex lobes at o */
static double vdsf(const ip_dsf *d, const double o[3]){double f=0;for(size_t k=0;k<d->n;k++){const ip_lobe*L=&d->l[k];double c=gn_ip_dot(L->c,o);double s2=L->sig*L->sig;if((1-c)>25*s2)continue;f+=gn_ip_amp(L->m,L->sig)*exp((c-1)/s2);}return f;}
int main(int argc,char**argv){
 if(argc<2){fprintf(stderr,"usage: ralb_budget DIR\n");return 2;} const char*dir=argv[1]; double tcut[2]={82.5,85};
 char path[4096]; snprintf(path,sizeof path,"%s/params.json",dir); FILE*f=fopen(path,"rb"); static char js[65536]; size_t nn=fread(js,1,sizeof js-1,f); js[nn]=0; fclose(f);
 gn_walter_params p; memset(&p,0,sizeof p); p.model=strstr(js,"\"thin\"")?GN_MODEL_THIN:GN_MODEL_WALTER;
 p.kd=jnum(js,"kd",0);p.ksr=jnum(js,"ksr",0);p.f0r=jnum(js,"f0r",0);p.alpha_r=jnum(js,"alpha_r",0);p.alpha_rx=p.alpha_ry=p.alpha_r;p.kst=jnum(js,"kst",0);p.f0t=jnum(js,"f0t",0);p.alpha_t=jnum(js,"alpha_t",0);p.eta_i=1;p.eta_o=jnum(js,"eta",1.5);p.kdt=jnum(js,"kdt",0);
 gn_walter m; gn_walter_init(&m,&p,NULL);
 DIR*dp=opendir(dir); struct dirent*de; char*names[64]; int n=0; while((de=readdir(dp))){ if((de->d_name[0]=='r'||de->d_name[0]=='t')&&de->d_name[1]=='_') names[n++]=strdup(de->d_name);} closedir(dp); qsort(names,n,sizeof*names,cmps);
 gn_fit_data d; gn_fit_data_init(&d); gn_err e; gn_err_clear(&e);
 for(int k=0;k<n;k++){snprintf(path,sizeof path,"%s/%s",dir,names[k]); if(gn_fit_data_load_pab(&d,path,&e)){fprintf(stderr,"%s\n",e.msg);return 1;}}
 gn_fit_data_weights_threads(&d,8,2,&e);
 gn_interp_opts o; gn_interp_opts_default(&o); o.nthreads=2; gn_interp*ip; gn_interp_stats st;
 if(gn_interp_build(&d,&o,&ip,&st,&e)){fprintf(stderr,"%s\n",e.msg);return 1;}
 for(size_t g=0;g<d.ngroups;g++){ if(d.groups[g].hemisphere!='r')continue;
  double i[3]; gn_dir_from_pab(d.groups[g].theta_i,d.groups[g].phi_i,i);
  double Rm,Tm,R,T; gn_walter_albedo(&m,i,64,&Rm,&Tm); gn_interp_albedo(ip,i,&R,&T);
  double sd=0,sm=0,sf=0,sw=0,tmax=0; size_t ns=0;
  for(size_t s=0;s<d.n;s++){ if(d.s[s].group!=(int)g)continue; const double*ov=d.s[s].o; double c=fabs(ov[2]);
   sd+=d.s[s].w*d.s[s].y*c; sm+=d.s[s].w*gn_walter_value(&m,i,ov)*c; sf+=d.s[s].w*gn_ip_eval_fwd(ip,i,ov)*c; sw+=d.s[s].w; ns++; double th=acos(c)/IP_DEG; if(th>tmax)tmax=th;}
  /* vertex */
  const ip_mesh*M=&ip->side[0]; const ip_vert*V=NULL; for(size_t k=0;k<M->nv;k++) if(M->v[k].kind==0 && fabs(acos(M->v[k].d[2])-d.groups[g].theta_i*IP_DEG)<1e-6) V=&M->v[k];
  printf("θi %4.1f: n %zu θo max %.2f  Σw %.4f (2π %.4f)\n",d.groups[g].theta_i,ns,tmax,sw,2*IP_PI);
  printf("  model albedo %.5f  interp albedo %.5f (%+.2f%%)\n",Rm,R,100*(R-Rm)/Rm);
  printf("  on the samples' quadrature: data %.5f model %.5f interp(fwd) %.5f\n",sd,sm,sf);
  for(int c=0;c<2;c++){ double mu1=cos(tcut[c]*IP_DEG); int NM=400,NP=3600; double bm=0,bv=0;
   for(int a=0;a<NM;a++){double mu=mu1*(a+0.5)/NM, st2=sqrt(1-mu*mu); for(int b=0;b<NP;b++){double ph=2*IP_PI*(b+0.5)/NP; double ov[3]={st2*cos(ph),st2*sin(ph),mu}; double dw=(mu1/NM)*(2*IP_PI/NP);
     bm+=gn_walter_value(&m,i,ov)*mu*dw; if(V){ /* mesh frame: iso rotation; measured at φ 0 so same? */ bv+=vdsf(&V->dsf[0],ov)*dw;} }}
   printf("  beyond θo %.1f: model %.5f (%.2f%% of its albedo)  vertex lobes %.5f   -> sampled region model %.5f lobes %.5f\n",tcut[c],bm,100*bm/Rm,bv,Rm-bm,R-bv);
  }
  if(V){ printf("  vertex vtot %.5f nlobes %zu evis %.5f\n",V->dsf[0].vtot,V->dsf[0].n,V->evis[0]); }
 }
 return 0;}
