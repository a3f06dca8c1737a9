<scene version="3.0.0">
  <integrator type="aov"><string name="aovs" value="dd.y:depth,nn:sh_normal,gn:geo_normal,pp:position,uv:uv"/></integrator>
  <sensor type="perspective"><float name="near_clip" value="0.00001"/><float name="fov" value="40"/><string name="fov_axis" value="y"/><transform name="to_world"><lookat origin="0, 0.9, 1.2" target="0, 0.05, -6" up="0, 1, 0"/></transform><sampler type="stratified"><integer name="sample_count" value="1"/><boolean name="jitter" value="false"/></sampler><film type="hdrfilm"><integer name="width" value="128"/><integer name="height" value="128"/><string name="pixel_format" value="rgb"/><rfilter type="box"/></film></sensor>
  <shape type="ply" id="o0-0"><string name="filename" value="o0-0.ply"/></shape>
  <shape type="ply" id="o1-0"><string name="filename" value="o1-0.ply"/></shape>
  <shape type="ply" id="o2-0"><string name="filename" value="o2-0.ply"/></shape>
</scene>
