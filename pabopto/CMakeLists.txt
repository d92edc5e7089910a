# pabopto
