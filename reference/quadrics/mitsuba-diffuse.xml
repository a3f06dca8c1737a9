<scene version="3.0.0">
  <integrator type="path"><integer name="max_depth" value="2"/></integrator>
  <sensor type="perspective"><float name="near_clip" value="0.00001"/><float name="fov" value="38"/><string name="fov_axis" value="y"/><transform name="to_world"><lookat origin="0, 3.8, 11.5" target="0, 0.9, 0" up="0, 1, 0"/></transform><sampler type="stratified"><integer name="sample_count" value="1"/><boolean name="jitter" value="false"/></sampler><film type="hdrfilm"><integer name="width" value="128"/><integer name="height" value="128"/><string name="pixel_format" value="rgb"/><rfilter type="box"/></film></sensor>
  <emitter type="point"><point name="position" value="-6, 9, 7"/><rgb name="intensity" value="3.141592653589793, 3.141592653589793, 3.141592653589793"/></emitter>
  <shape type="sphere" id="o0"><transform name="to_world"><matrix value="0 1 0 -2.3 0 0 1 1 1 0 0 0.3 0 0 0 1"/></transform><bsdf type="twosided"><bsdf type="diffuse"><rgb name="reflectance" value="1, 1, 1"/></bsdf></bsdf></shape>
  <shape type="ply" id="o1-0"><string name="filename" value="o1-0.ply"/><bsdf type="twosided"><bsdf type="diffuse"><rgb name="reflectance" value="1, 1, 1"/></bsdf></bsdf></shape>
  <shape type="ply" id="o1-1"><string name="filename" value="o1-1.ply"/><bsdf type="twosided"><bsdf type="diffuse"><rgb name="reflectance" value="1, 1, 1"/></bsdf></bsdf></shape>
  <shape type="ply" id="o1-2"><string name="filename" value="o1-2.ply"/><bsdf type="twosided"><bsdf type="diffuse"><rgb name="reflectance" value="1, 1, 1"/></bsdf></bsdf></shape>
  <shape type="ply" id="o2-0"><string name="filename" value="o2-0.ply"/><bsdf type="twosided"><bsdf type="diffuse"><rgb name="reflectance" value="1, 1, 1"/></bsdf></bsdf></shape>
  <shape type="ply" id="o2-1"><string name="filename" value="o2-1.ply"/><bsdf type="twosided"><bsdf type="diffuse"><rgb name="reflectance" value="1, 1, 1"/></bsdf></bsdf></shape>
  <shape type="ply" id="o3-0"><string name="filename" value="o3-0.ply"/><bsdf type="twosided"><bsdf type="diffuse"><rgb name="reflectance" value="1, 1, 1"/></bsdf></bsdf></shape>
</scene>
