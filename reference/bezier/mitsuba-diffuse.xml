<scene version="3.0.0">
  <integrator type="path"><integer name="max_depth" value="2"/></integrator>
  <sensor type="perspective"><float name="near_clip" value="0.00001"/><float name="fov" value="40"/><string name="fov_axis" value="y"/><transform name="to_world"><lookat origin="0, 6, 10.5" target="0, 0.8, 0.4" up="0, 1, 0"/></transform><sampler type="stratified"><integer name="sample_count" value="1"/><boolean name="jitter" value="false"/></sampler><film type="hdrfilm"><integer name="width" value="128"/><integer name="height" value="128"/><string name="pixel_format" value="rgb"/><rfilter type="box"/></film></sensor>
  <emitter type="point"><point name="position" value="-6, 10, 6"/><rgb name="intensity" value="3.141592653589793, 3.141592653589793, 3.141592653589793"/></emitter>
  <shape type="ply" id="o0-0"><string name="filename" value="o0-0.ply"/><bsdf type="twosided"><bsdf type="diffuse"><rgb name="reflectance" value="1, 1, 1"/></bsdf></bsdf></shape>
  <shape type="ply" id="o0-1"><string name="filename" value="o0-1.ply"/><bsdf type="twosided"><bsdf type="diffuse"><rgb name="reflectance" value="1, 1, 1"/></bsdf></bsdf></shape>
  <shape type="ply" id="o0-2"><string name="filename" value="o0-2.ply"/><bsdf type="twosided"><bsdf type="diffuse"><rgb name="reflectance" value="1, 1, 1"/></bsdf></bsdf></shape>
  <shape type="ply" id="o0-3"><string name="filename" value="o0-3.ply"/><bsdf type="twosided"><bsdf type="diffuse"><rgb name="reflectance" value="1, 1, 1"/></bsdf></bsdf></shape>
  <shape type="ply" id="o0-4"><string name="filename" value="o0-4.ply"/><bsdf type="twosided"><bsdf type="diffuse"><rgb name="reflectance" value="1, 1, 1"/></bsdf></bsdf></shape>
  <shape type="ply" id="o0-5"><string name="filename" value="o0-5.ply"/><bsdf type="twosided"><bsdf type="diffuse"><rgb name="reflectance" value="1, 1, 1"/></bsdf></bsdf></shape>
  <shape type="sphere" id="o1"><transform name="to_world"><matrix value="0 0.7 0 2.2 0 0 0.7 0.7 0.7 0 0 2.4 0 0 0 1"/></transform><bsdf type="twosided"><bsdf type="diffuse"><rgb name="reflectance" value="1, 1, 1"/></bsdf></bsdf></shape>
  <shape type="ply" id="o2-0"><string name="filename" value="o2-0.ply"/><bsdf type="twosided"><bsdf type="diffuse"><rgb name="reflectance" value="1, 1, 1"/></bsdf></bsdf></shape>
</scene>
