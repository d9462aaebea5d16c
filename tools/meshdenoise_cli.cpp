#include <cstdio>
#include <fstream>
#include <sstream>
#include "denoise/ntf.h"
#include "denoise/tensor_field.h"
#include "eval/metrics.h"
#include "io/simple_formats.h"
static std::string slurp(const char* p){std::ifstream f(p,std::ios::binary);std::stringstream s;s<<f.rdbuf();return s.str();}
int main(int argc,char**argv){
  auto noisy=md::read_off(slurp(argv[1])); auto clean=md::read_off(slurp(argv[2]));
  if(!noisy.ok()){printf("%s\n",noisy.status().message().c_str());return 1;}
  auto cs=md::compute_saliency(clean.value(),10.0); int c[3]={0,0,0};
  for(auto k:cs.classes) if((int)k<3) c[(int)k]++;
  printf("clean classes surf %d crease %d corner %d\n",c[0],c[1],c[2]);
  auto r=md::denoise_ntf(noisy.value());
  if(!r.ok()){printf("%s\n",r.status().message().c_str());return 1;}
  printf("in Ea %.3f  out Ea %.3f vol %.3f%%  %.3fs\n", md::mean_normal_error_deg(noisy.value(),clean.value()),
    md::mean_normal_error_deg(r.value().mesh,clean.value()), md::volume_change_pct(r.value().mesh,clean.value()), r.value().seconds.total);
}
