<scene version="3.0.0">
  <integrator type="path"><integer name="max_depth" value="2"/></integrator>
  <sensor type="perspective"><float name="near_clip" value="0.00001"/><float name="fov" value="40"/><string name="fov_axis" value="y"/><transform name="to_world"><lookat origin="0, 0.9, 1.2" target="0, 0.05, -6" up="0, 1, 0"/></transform><sampler type="stratified"><integer name="sample_count" value="1"/><boolean name="jitter" value="false"/></sampler><film type="hdrfilm"><integer name="width" value="128"/><integer name="height" value="128"/><string name="pixel_format" value="rgb"/><rfilter type="box"/></film></sensor>
  <emitter type="directional"><vector name="direction" value="-0.3, -1, -0.4"/><rgb name="irradiance" value="2.827433388230814, 2.827433388230814, 2.827433388230814"/></emitter>
  <shape type="ply" id="o0-0"><string name="filename" value="o0-0.ply"/><bsdf type="twosided"><bsdf type="diffuse"><rgb name="reflectance" value="1, 1, 1"/></bsdf></bsdf></shape>
  <shape type="ply" id="o1-0"><string name="filename" value="o1-0.ply"/><bsdf type="twosided"><bsdf type="diffuse"><rgb name="reflectance" value="1, 1, 1"/></bsdf></bsdf></shape>
  <shape type="ply" id="o2-0"><string name="filename" value="o2-0.ply"/><bsdf type="twosided"><bsdf type="diffuse"><rgb name="reflectance" value="1, 1, 1"/></bsdf></bsdf></shape>
</scene>
