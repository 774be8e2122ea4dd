<?xml version="1.0" encoding="UTF-8"?>
<!-- Benchmark setup for the MakeHuman default skeleton (../shared/fixtures/rigs/makehuman_default_rig.glb),
     used by `npm run bench` until the bundled characters exist. -->
<sketchExpressSetup version="1" name="MakeHuman default skeleton (bench)">
  <canvas id="browR" width="200" height="100" dx="0.008" dy="0.008" z="tangent"><joint name="oculi02.R"/><joint name="oculi01.R"/></canvas>
  <canvas id="browL" width="200" height="100" dx="0.008" dy="0.008" z="tangent"><joint name="oculi01.L"/><joint name="oculi02.L"/></canvas>
  <canvas id="cheekR" width="200" height="200" dx="0.008" dy="0.008" z="tangent"><joint name="risorius02.R"/><joint name="levator04.R"/><joint name="levator03.R"/></canvas>
  <canvas id="cheekL" width="200" height="200" dx="0.008" dy="0.008" z="tangent"><joint name="levator03.L"/><joint name="levator04.L"/><joint name="risorius02.L"/></canvas>
  <canvas id="nose" width="200" height="100" dx="0.006" dy="0.006" z="normal"><joint name="levator02.R"/><joint name="levator06.R"/><joint name="levator06.L"/><joint name="levator02.L"/></canvas>
  <canvas id="upperLip" width="400" height="200" dx="0.01" dy="0.01" z="tangent" selfCollision="on">
    <joint name="risorius03.R"/><joint name="oris03.R"/><joint name="oris05"/><joint name="oris03.L"/><joint name="risorius03.L"/>
  </canvas>
  <canvas id="lowerLip" width="400" height="200" dx="0.01" dy="0.01" z="tangent" selfCollision="on">
    <joint name="levator05.R"/><joint name="oris07.R"/><joint name="oris02"/><joint name="oris07.L"/><joint name="levator05.L"/>
  </canvas>
</sketchExpressSetup>
