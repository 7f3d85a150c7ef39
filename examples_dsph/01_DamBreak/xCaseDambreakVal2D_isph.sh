#!/bin/bash
# DualSPHysics's xCaseDambreakVal2D script, pointing dirbin at isph's drop-in links
# (create them with: isph dropin ../../target/dropin).
fail () { echo "Execution aborted."; exit 1; }
export dirbin=${dirbin:-../../target/dropin}
export name=CaseDambreakVal2D
export dirout=${name}_out
export diroutdata=${dirout}/data
gencase="${dirbin}/GenCase_linux64"
dualsphysicscpu="${dirbin}/DualSPHysics5.4CPU_linux64"
partvtk="${dirbin}/PartVTK_linux64"
partvtkout="${dirbin}/PartVTKOut_linux64"
rm -rf ${dirout}
${gencase} ${name}_Def ${dirout}/${name} -save:all || fail
${dualsphysicscpu} -cpu ${dirout}/${name} ${dirout} -dirdataout data -svres || fail
export dirout2=${dirout}/particles
${partvtk} -dirdata ${diroutdata} -savevtk ${dirout2}/PartFluid -onlytype:-all,+fluid || fail
${partvtkout} -dirdata ${diroutdata} -savevtk ${dirout2}/PartFluidOut -SaveResume ${dirout2}/_ResumeFluidOut || fail
echo "All done"
