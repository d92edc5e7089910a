# bsdf
