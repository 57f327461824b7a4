function data = jointkin_load(file)
%JOINTKIN_LOAD  Load a jointkin HDF5 results file (layout 1.x) into a struct.
%
%   data = jointkin_load('out.h5')
%
%   Works in MATLAB (h5info / h5read / h5readatt) and in GNU Octave. Octave 7
%   (Debian 12) has no h5info/h5read/h5readatt; there the loader falls back
%   on Octave's own HDF5 reader, load('-hdf5', file, 'subjects'), for the
%   numbers (exact, binary) and on the HDF5 tool h5dump (Debian package
%   hdf5-tools) for the structure and the attributes. An Octave that has
%   h5read (a later version, or the hdf5oct package loaded) uses the MATLAB
%   path.
%
%   Result (f(name) is a valid field name made from the HDF5 name with
%   matlab.lang.makeValidName, kept unique among its siblings and apart from
%   the fixed fields below; the original names are always in the info fields):
%
%   data.info              file attributes: format, format_version ('1.3'),
%                          program, program_version, created_utc,
%                          angle_unit, length_unit, time_unit, file,
%                          provenance (model_file, model_sha256, command_line),
%                          interrupted ('SIGINT'/'SIGTERM', only in the file
%                          of a stopped run; it holds the finished subjects),
%                          subjects (HDF5 names), subject_fields (their fields),
%                          failed_subjects, failed_errors (subjects a batch run
%                          could not process, status "failed": skipped)
%   data.(f(subject))
%     .info                name, the subject attributes (static_file, ...),
%                          trials (HDF5 names), trial_fields
%     .calibration
%       .segments.(f(segment)).X_LcsAcs, .X_GcsLcs, .X_GcsAcs   4 x 4 [R p; 0 0 0 1]
%       .segment_names     cellstr (HDF5 names), .segment_fields (their fields)
%       .landmarks         K x 3 (metres, lab frame), .landmark_names (cellstr)
%     .static.(f(joint))   the static posture, like a trial's joint (1 x 3, no time)
%     .(f(trial))
%       .info              name, source_file, source_sha256, source_unit,
%                          frame_count, joints (HDF5 names), joint_fields
%       .(f(joint))
%         .(f(angle_set))  N x 3 clinical angles (h5read's 3 x N transposed back)
%         .time            N x 1, seconds
%         .valid           N x 1 logical
%         .flags           N x 1 uint8 (bits: docs/hdf5-layout.md)
%         .columns         struct: .(f(angle_set)) = cellstr of the column names
%         .units           angle unit of the angle sets ('deg' or 'rad')
%         .name, .side, .proximal, .distal
%         .angle_sets      cellstr (HDF5 names, flag-bit order), .set_fields
%         .sets.(f(angle_set))  name, columns, units, sequence, rotation_type,
%                          sequence_rotation, signs, offsets, positive, gimbal_margin
%
%   Example:
%     d = jointkin_load('out.h5');
%     k = d.s01.jump_dynamic.knee;
%     plot(k.time, k.grood_suntay(:, 1)); ylabel([k.columns.grood_suntay{1} ' (' k.units ')'])
%
%   NaN marks a frame whose angles could not be computed (valid = false).
%   The reader accepts format 'jointkin-results', format_version_major 1 and
%   any minor version; anything else is an error (identifier jointkin_load:format).

  if nargin < 1 || ~(ischar(file) || (isstring(file) && isscalar(file)))
    error('jointkin_load:usage', 'usage: data = jointkin_load(file)');
  end
  file = char(file);
  if ~exist(file, 'file')
    error('jointkin_load:notFound', '%s: no such file', file);
  end
  h5 = jk_open(file);

  % ---- format check
  if ~jk_has_att(h5, '/', 'format')
    error('jointkin_load:format', ...
          '%s: not a jointkin results file: root attribute ''format'' is missing', file);
  end
  fmt = jk_text(jk_att(h5, '/', 'format'));
  if ~strcmp(fmt, 'jointkin-results')
    error('jointkin_load:format', ...
          '%s: not a jointkin results file: format is ''%s'', expected ''jointkin-results''', ...
          file, fmt);
  end
  if ~jk_has_att(h5, '/', 'format_version_major')
    error('jointkin_load:format', '%s: root attribute ''format_version_major'' is missing', file);
  end
  major = jk_num(jk_att(h5, '/', 'format_version_major'));
  minor = 0;
  if jk_has_att(h5, '/', 'format_version_minor')
    minor = jk_num(jk_att(h5, '/', 'format_version_minor'));
  end
  if major ~= 1
    error('jointkin_load:format', ...
          '%s: layout version %d.%d is not supported: this reader reads version 1.x', ...
          file, major, minor);
  end

  % ---- file info
  info = struct('file', file, 'format', fmt, ...
                'format_version', sprintf('%d.%d', major, minor));
  info = jk_copy_atts(h5, '/', info, {'program', 'program_version', 'created_utc', ...
                                      'angle_unit', 'length_unit', 'time_unit'});
  % a run stopped by SIGINT/SIGTERM publishes only the subjects it finished
  if jk_has_att(h5, '/', 'interrupted')
    info.interrupted = jk_text(jk_att(h5, '/', 'interrupted'));
    warning('jointkin_load:interrupted', ...
            '%s: written by a run stopped by %s; it holds only the subjects finished by then (rerun the same command to complete it)', ...
            file, info.interrupted);
  end
  info.provenance = struct();
  if jk_is_group(h5, '/provenance')
    info.provenance = jk_copy_atts(h5, '/provenance', struct(), ...
                                   {'model_file', 'model_sha256', 'command_line'});
  end
  subjects = {};
  if jk_is_group(h5, '/subjects')
    subjects = jk_groups(h5, '/subjects');
  end
  % a subject a batch run could not process (status "failed") is skipped
  failed = false(size(subjects));
  errors = cell(size(subjects));
  for s = 1:numel(subjects)
    sp = ['/subjects/' subjects{s}];
    if jk_has_att(h5, sp, 'status') && strcmp(jk_text(jk_att(h5, sp, 'status')), 'failed')
      failed(s) = true;
      errors{s} = '(no error message)';
      if jk_has_att(h5, sp, 'error')
        errors{s} = jk_text(jk_att(h5, sp, 'error'));
      end
    end
  end
  info.failed_subjects = subjects(failed);
  info.failed_errors = errors(failed);
  subjects = subjects(~failed);
  info.subjects = subjects;
  info.subject_fields = jk_fields(subjects, {'info'});
  data = struct('info', info);

  for s = 1:numel(subjects)
    sp = ['/subjects/' subjects{s}];
    subj = struct();
    sinfo = struct('name', subjects{s});
    sinfo = jk_copy_atts(h5, sp, sinfo, jk_att_names(h5, sp));

    % calibration
    cal = struct('segments', struct(), 'segment_names', {{}}, 'segment_fields', {{}}, ...
                 'landmarks', zeros(0, 3), 'landmark_names', {{}});
    cp = [sp '/calibration'];
    if jk_is_group(h5, cp)
      segs = jk_groups(h5, cp);
      segf = jk_fields(segs, {});
      cal.segment_names = segs;
      cal.segment_fields = segf;
      for g = 1:numel(segs)
        seg = struct();
        gp = [cp '/' segs{g}];
        names = jk_datasets(h5, gp);
        fields = jk_fields(names, {});
        for k = 1:numel(names)
          seg.(fields{k}) = jk_read(h5, [gp '/' names{k}]).';  % 4 x 4: h5read's transpose undone
        end
        cal.segments.(segf{g}) = seg;
      end
      if any(strcmp(jk_datasets(h5, cp), 'landmarks'))
        lp = [cp '/landmarks'];
        cal.landmarks = reshape(jk_read(h5, lp), 3, []).';
        if jk_has_att(h5, lp, 'names')
          cal.landmark_names = reshape(jk_texts(jk_att(h5, lp, 'names')), 1, []);
        end
      end
    end
    subj.calibration = cal;

    % static posture
    st = struct();
    jp = [sp '/static/joints'];
    if jk_is_group(h5, jp)
      jn = jk_groups(h5, jp);
      jf = jk_fields(jn, {'info'});
      for j = 1:numel(jn)
        st.(jf{j}) = jk_joint(h5, [jp '/' jn{j}], jn{j}, false);
      end
    end
    subj.static = st;

    % trials
    trials = {};
    if jk_is_group(h5, [sp '/trials'])
      trials = jk_groups(h5, [sp '/trials']);
    end
    tfields = jk_fields(trials, {'info', 'calibration', 'static'});
    sinfo.trials = trials;
    sinfo.trial_fields = tfields;
    for t = 1:numel(trials)
      tp = [sp '/trials/' trials{t}];
      tinfo = struct('name', trials{t});
      tinfo = jk_copy_atts(h5, tp, tinfo, jk_att_names(h5, tp));
      trial = struct();
      time = [];
      if any(strcmp(jk_datasets(h5, tp), 'time'))
        time = double(reshape(jk_read(h5, [tp '/time']), [], 1));
      end
      joints = {};
      if jk_is_group(h5, [tp '/joints'])
        joints = jk_groups(h5, [tp '/joints']);
      end
      jfields = jk_fields(joints, {'info'});
      tinfo.joints = joints;
      tinfo.joint_fields = jfields;
      for j = 1:numel(joints)
        joint = jk_joint(h5, [tp '/joints/' joints{j}], joints{j}, true);
        joint.time = time;
        trial.(jfields{j}) = joint;
      end
      trial.info = tinfo;
      subj.(tfields{t}) = trial;
    end
    subj.info = sinfo;
    data.(info.subject_fields{s}) = subj;
  end
end

% ============================================================== one joint group

function joint = jk_joint(h5, jp, name, dynamic)
  reserved = {'time', 'valid', 'flags', 'columns', 'units', 'name', 'side', 'proximal', ...
              'distal', 'angle_sets', 'set_fields', 'sets'};
  joint = struct('name', name, 'side', 'none', 'proximal', '', 'distal', '');
  for a = {'side', 'proximal', 'distal'}
    if jk_has_att(h5, jp, a{1})
      joint.(a{1}) = jk_text(jk_att(h5, jp, a{1}));
    end
  end
  dsets = jk_datasets(h5, jp);
  if jk_has_att(h5, jp, 'angle_sets')
    sets = jk_texts(jk_att(h5, jp, 'angle_sets'));
    sets = sets(ismember(sets, dsets));
  else
    sets = dsets(~ismember(dsets, {'valid', 'flags'}));
  end
  sets = reshape(sets, 1, []);
  fields = jk_fields(sets, reserved);
  joint.angle_sets = sets;
  joint.set_fields = fields;
  joint.columns = struct();
  joint.sets = struct();
  joint.units = '';
  for k = 1:numel(sets)
    sp = [jp '/' sets{k}];
    arr = jk_read(h5, sp);               % h5read orientation: 3 x N
    joint.(fields{k}) = double(reshape(arr, size(arr, 1), []).');
    meta = struct('name', sets{k});
    meta = jk_copy_atts(h5, sp, meta, {'units', 'sequence', 'rotation_type'});
    for a = {'columns', 'positive'}
      if jk_has_att(h5, sp, a{1})
        meta.(a{1}) = reshape(jk_texts(jk_att(h5, sp, a{1})), 1, []);
      end
    end
    for a = {'sequence_rotation', 'signs', 'offsets', 'gimbal_margin'}
      if jk_has_att(h5, sp, a{1})
        meta.(a{1}) = reshape(double(jk_att(h5, sp, a{1})), 1, []);
      end
    end
    if ~isfield(meta, 'columns')
      meta.columns = arrayfun(@(c) sprintf('angle%d', c), 1:size(joint.(fields{k}), 2), ...
                              'UniformOutput', false);
    end
    joint.columns.(fields{k}) = meta.columns;
    joint.sets.(fields{k}) = meta;
    if isfield(meta, 'units') && isempty(joint.units)
      joint.units = meta.units;
    end
  end
  if any(strcmp(dsets, 'valid'))
    joint.valid = logical(reshape(jk_read(h5, [jp '/valid']), [], 1));
  end
  if any(strcmp(dsets, 'flags'))
    joint.flags = uint8(reshape(jk_read(h5, [jp '/flags']), [], 1));
  end
  if dynamic
    joint.time = [];                     % filled in by the caller (the trial's time)
  end
end

% ============================================================== names and values

function f = jk_fields(names, reserved)
  % valid, unique field names for the HDF5 names, none of them in reserved
  if isempty(names)
    f = {};
    return;
  end
  f = matlab.lang.makeValidName(names);
  f = matlab.lang.makeUniqueStrings(f, reserved);
end

function s = jk_copy_atts(h5, path, s, names)
  for k = 1:numel(names)
    if jk_has_att(h5, path, names{k})
      v = jk_att(h5, path, names{k});
      field = jk_fields(names(k), {'name', 'trials', 'trial_fields', 'joints', 'joint_fields'});
      if ischar(v) || iscell(v) || (exist('isstring', 'builtin') && isstring(v))
        t = jk_texts(v);
        if numel(t) == 1
          s.(field{1}) = t{1};
        else
          s.(field{1}) = reshape(t, 1, []);
        end
      else
        s.(field{1}) = reshape(double(v), 1, []);
      end
    end
  end
end

function t = jk_text(v)
  c = jk_texts(v);
  if isempty(c)
    t = '';
  else
    t = c{1};
  end
end

function c = jk_texts(v)
  % any string attribute value (char, cellstr, string array) -> cellstr column
  if iscell(v)
    c = cellfun(@char, v(:), 'UniformOutput', false);
  elseif exist('isstring', 'builtin') && isstring(v)
    c = cellstr(v(:));
  elseif ischar(v)
    if size(v, 1) <= 1
      c = {v};
    else
      c = cellstr(v);                    % fixed-length string arrays: one row each
    end
  else
    c = {num2str(v)};
  end
  c = cellfun(@(x) deblank(x), c, 'UniformOutput', false);
end

function n = jk_num(v)
  n = double(v(1));
end

% ============================================================== the HDF5 back ends
% h5 = jk_open(file): kind 'matlab' (h5info/h5read/h5readatt) or 'octave'
% (load -hdf5 + h5dump); both give the same values, in h5read's orientation.
% A node (group or dataset) holds its child names, its attribute names, its
% attribute values (Octave only; MATLAB reads them with h5readatt) and, for a
% dataset, its rank (0 = scalar).

function h5 = jk_open(file)
  h5 = struct('file', file, 'kind', '', 'map', [], 'tree', {{}}, 'loaded', []);
  if exist('h5info') && exist('h5read') && exist('h5readatt')  %#ok<EXIST>
    h5.kind = 'matlab';
    try
      info = h5info(file);
    catch err
      error('jointkin_load:format', '%s: not a readable HDF5 file (%s)', file, err.message);
    end
    h5.map = containers.Map('KeyType', 'char', 'ValueType', 'any');  % a hash map in MATLAB
    jk_matlab_nodes(h5.map, info);
  else
    h5.kind = 'octave';
    h5.tree = jk_h5dump_tree(file);      % Octave's containers.Map is slow for many keys
    h5.loaded = struct();
    if jk_is_group(h5, '/subjects')
      h5.loaded = jk_octave_load(file);
    end
  end
end

function node = jk_new_node(kind, name)
  node = struct('kind', kind, 'name', name, 'groups', {{}}, 'gidx', zeros(1, 0), ...
                'datasets', {{}}, 'didx', zeros(1, 0), 'atts', {{}}, 'vals', {{}}, 'rank', -1);
end

function jk_matlab_nodes(map, info)
  % h5info's recursive group structs -> map(path) = node
  node = jk_new_node('group', info.Name);
  for k = 1:numel(info.Groups)
    full = info.Groups(k).Name;
    slash = find(full == '/', 1, 'last');
    node.groups{end + 1} = full(slash + 1:end);
    jk_matlab_nodes(map, info.Groups(k));
  end
  for k = 1:numel(info.Datasets)
    d = info.Datasets(k);
    node.datasets{end + 1} = d.Name;
    dnode = jk_new_node('dataset', d.Name);
    if isfield(d, 'Dataspace') && isfield(d.Dataspace, 'Size')
      dnode.rank = numel(d.Dataspace.Size);
    end
    if ~isempty(d.Attributes)
      dnode.atts = {d.Attributes.Name};
    end
    map(jk_join(info.Name, d.Name)) = dnode;
  end
  if ~isempty(info.Attributes)
    node.atts = {info.Attributes.Name};
  end
  map(info.Name) = node;
end

function p = jk_join(parent, name)
  if strcmp(parent, '/')
    p = ['/' name];
  else
    p = [parent '/' name];
  end
end

function node = jk_node_at(h5, path)
  % the node of an absolute path, or [] if there is none
  node = [];
  if strcmp(h5.kind, 'matlab')
    if h5.map.isKey(path)
      node = h5.map(path);
    end
    return;
  end
  idx = 1;
  if ~strcmp(path, '/')
    parts = regexp(path(2:end), '/', 'split');
    for k = 1:numel(parts)
      here = h5.tree{idx};
      g = find(strcmp(here.groups, parts{k}), 1);
      if ~isempty(g)
        idx = here.gidx(g);
        continue;
      end
      d = find(strcmp(here.datasets, parts{k}), 1);
      if isempty(d) || k < numel(parts)
        return;
      end
      idx = here.didx(d);
    end
  end
  node = h5.tree{idx};
end

function tf = jk_is_group(h5, path)
  node = jk_node_at(h5, path);
  tf = ~isempty(node) && strcmp(node.kind, 'group');
end

function g = jk_groups(h5, path)
  node = jk_node_at(h5, path);
  g = reshape(node.groups, 1, []);
end

function d = jk_datasets(h5, path)
  node = jk_node_at(h5, path);
  d = {};
  if ~isempty(node)
    d = reshape(node.datasets, 1, []);
  end
end

function n = jk_att_names(h5, path)
  node = jk_node_at(h5, path);
  n = reshape(node.atts, 1, []);
end

function tf = jk_has_att(h5, path, name)
  node = jk_node_at(h5, path);
  tf = ~isempty(node) && any(strcmp(node.atts, name));
end

function v = jk_att(h5, path, name)
  if strcmp(h5.kind, 'matlab')
    v = h5readatt(h5.file, path, name);
  else
    node = jk_node_at(h5, path);
    v = node.vals{find(strcmp(node.atts, name), 1)};
  end
end

function a = jk_read(h5, path)
  % a dataset in h5read's orientation (dimensions reversed from h5py's)
  if strcmp(h5.kind, 'matlab')
    a = h5read(h5.file, path);
    return;
  end
  parts = regexp(path(2:end), '/', 'split');
  if ~strcmp(parts{1}, 'subjects')
    error('jointkin_load:octave', 'the Octave reader reads datasets under /subjects only (%s)', ...
          path);
  end
  v = h5.loaded;
  here = '/subjects';
  for k = 2:numel(parts)
    node = jk_node_at(h5, here);
    children = sort([node.groups, node.datasets]);     % HDF5's and load's order: by name
    names = fieldnames(v);
    if numel(names) ~= numel(children)
      error('jointkin_load:octave', ['%s: Octave''s load read %d items where the file has ' ...
            '%d; it cannot map the names'], here, numel(names), numel(children));
    end
    idx = find(strcmp(children, parts{k}), 1);
    if isempty(idx)
      error('jointkin_load:octave', '%s: no item %s', here, parts{k});
    end
    v = v.(names{idx});
    here = [here '/' parts{k}];
  end
  a = v;
  node = jk_node_at(h5, path);
  if node.rank == 1
    a = reshape(a, [], 1);               % h5read gives a 1-D dataset as a column, load a row
  end
end

function loaded = jk_octave_load(file)
  % Octave reads the numeric datasets of /subjects as nested structs; every
  % name is made a valid identifier, in HDF5's name order (mapped in jk_read).
  try
    s = load('-hdf5', file, 'subjects');
  catch err
    error('jointkin_load:octave', '%s: Octave''s load -hdf5 failed: %s', file, err.message);
  end
  if ~isstruct(s) || ~isfield(s, 'subjects')
    error('jointkin_load:octave', '%s: Octave''s load -hdf5 did not read /subjects', file);
  end
  loaded = s.subjects;
end

% ---------------------------------------------------------------- h5dump (Octave)

function tree = jk_h5dump_tree(file)
  % structure and attributes of the whole file from one `h5dump -A -e` run
  % (header and attributes only, no dataset data; strings escaped).
  % tree{1} is the root group; nodes refer to their children by index.
  cmd = sprintf('h5dump -A -e -w 0 -m %%.17g %s 2>&1', jk_shell_quote(file));
  [status, out] = system(cmd);
  if status == 127
    error('jointkin_load:octave', ['this Octave has no h5read: jointkin_load needs the ' ...
          'h5dump tool (Debian package hdf5-tools) to read attributes']);
  end
  if status ~= 0 || isempty(strfind(out, 'HDF5 "'))
    error('jointkin_load:format', '%s: not a readable HDF5 file (h5dump: %s)', file, ...
          strtrim(out(1:min(end, 300))));
  end
  lines = strtrim(regexp(out, '\r?\n', 'split'));
  tree = cell(1, 256);
  count = 0;
  stack = zeros(1, 0);                   % open blocks: node index, or 0 for other blocks
  i = 1;
  n = numel(lines);
  while i <= n
    line = lines{i};
    i = i + 1;
    if isempty(line)
      continue;
    end
    kind = {};
    if line(end) == '{'
      if strncmp(line, 'GROUP "', 7)
        kind = {'GROUP'};
      elseif strncmp(line, 'DATASET "', 9)
        kind = {'DATASET'};
      elseif strncmp(line, 'ATTRIBUTE "', 11)
        kind = {'ATTRIBUTE'};
      end
    end
    if ~isempty(kind)
      q = find(line == '"');
      name = line(q(1) + 1:q(end) - 1);
      open = stack(stack > 0);
      parent = 0;
      if ~isempty(open)
        parent = open(end);
      end
      if strcmp(kind{1}, 'ATTRIBUTE')
        [value, i] = jk_parse_attribute(lines, i);
        tree{parent}.atts{end + 1} = name;
        tree{parent}.vals{end + 1} = value;
        continue;
      end
      count = count + 1;
      if count > numel(tree)
        tree{2 * numel(tree)} = [];
      end
      if strcmp(kind{1}, 'GROUP')
        tree{count} = jk_new_node('group', name);
        if parent > 0
          tree{parent}.groups{end + 1} = name;
          tree{parent}.gidx(end + 1) = count;
        end
      else
        tree{count} = jk_new_node('dataset', name);
        tree{parent}.datasets{end + 1} = name;
        tree{parent}.didx(end + 1) = count;
      end
      stack(end + 1) = count;
    elseif line(end) == '{'
      stack(end + 1) = 0;                % HDF5 "file" {, DATATYPE ... {, and the like
    elseif strcmp(line, '}')
      stack(end) = [];
    elseif strncmp(line, 'DATASPACE', 9) && ~isempty(stack) && stack(end) > 0 && ...
           strcmp(tree{stack(end)}.kind, 'dataset')
      if ~isempty(strfind(line, 'SCALAR'))
        tree{stack(end)}.rank = 0;
      else
        dims = regexp(line, '\{\s*\(([^)]*)\)', 'tokens', 'once');
        if ~isempty(dims)
          tree{stack(end)}.rank = numel(strsplit(dims{1}, ','));
        end
      end
    end                                  % other lines: DATATYPE, HARDLINK, ...
  end
  tree = tree(1:count);
  if isempty(tree) || ~strcmp(tree{1}.name, '/')
    error('jointkin_load:format', '%s: h5dump printed no root group', file);
  end
end

function [value, i] = jk_parse_attribute(lines, i)
  % lines{i} is the first line inside ATTRIBUTE "..." {; returns after its }
  is_string = false;
  scalar = false;
  depth = 1;
  text = {};
  in_data = false;
  while i <= numel(lines) && depth > 0
    line = lines{i};
    i = i + 1;
    if in_data
      if strcmp(line, '}')
        in_data = false;
        depth = depth - 1;
      else
        text{end + 1} = line;
      end
      continue;
    end
    if strncmp(line, 'DATATYPE', 8)
      is_string = ~isempty(strfind(line, 'H5T_STRING'));
      if line(end) == '{'
        depth = depth + 1;
      end
    elseif strncmp(line, 'DATASPACE', 9)
      scalar = ~isempty(strfind(line, 'SCALAR'));
    elseif strcmp(line, 'DATA {')
      in_data = true;
      depth = depth + 1;
    elseif line(end) == '{'
      depth = depth + 1;
    elseif strcmp(line, '}')
      depth = depth - 1;
    end
  end
  body = strjoin(text, ' ');
  if is_string
    tok = regexp(body, '"((?:[^"\\]|\\.)*)"', 'tokens');
    value = cell(numel(tok), 1);
    for k = 1:numel(tok)
      value{k} = jk_unescape(tok{k}{1});
    end
    if scalar && numel(value) == 1
      value = value{1};
    end
  else
    body = regexprep(body, '\(\s*\d+(\s*,\s*\d+)*\s*\)\s*:', ' ');
    parts = regexp(body, '[^,\s]+', 'match');
    value = str2double(parts(:));
  end
end

function s = jk_unescape(s)
  % h5dump -e escapes: \" \\ \n \t \r \b \f and \ooo (octal, possibly sign-extended)
  if ~any(s == '\')
    return;
  end
  out = zeros(1, 0);
  k = 1;
  while k <= numel(s)
    c = s(k);
    if c == '\' && k < numel(s)
      d = s(k + 1);
      if any(d == '01234567')
        j = k + 1;
        while j <= numel(s) && any(s(j) == '01234567')
          j = j + 1;
        end
        out(end + 1) = mod(sum(double(s(k + 1:j - 1) - '0') .* 8 .^ (j - k - 2:-1:0)), 256);
        k = j;
        continue;
      end
      switch d
        case 'n', out(end + 1) = 10;
        case 't', out(end + 1) = 9;
        case 'r', out(end + 1) = 13;
        case 'b', out(end + 1) = 8;
        case 'f', out(end + 1) = 12;
        otherwise, out(end + 1) = double(d);
      end
      k = k + 2;
    else
      out(end + 1) = double(c);
      k = k + 1;
    end
  end
  s = char(out);
end

function q = jk_shell_quote(s)
  if ispc
    q = ['"' s '"'];
  else
    q = ['''' strrep(s, '''', '''\''''') ''''];
  end
end
