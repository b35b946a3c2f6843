#include "libdem/io/packing_lammps.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

namespace dem {

namespace {

struct Lines {
  std::string path;
  std::ifstream in;
  long number = 0;
  explicit Lines(const std::string& p) : path(p), in(p) {
    if (!in) throw std::invalid_argument(p + ": cannot be opened");
  }
  bool next(std::string& line) {
    if (!std::getline(in, line)) return false;
    ++number;
    if (line.size() > 4096) fail("a line of over 4096 characters: not a LAMMPS text file");
    return true;
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw std::invalid_argument(path + ":" + std::to_string(number) + ": " + what);
  }
};

std::vector<std::string> words(const std::string& line) {
  std::istringstream s(line.substr(0, line.find('#')));
  std::vector<std::string> w;
  for (std::string x; s >> x;) w.push_back(x);
  return w;
}

double number(const Lines& l, const std::string& word, const std::string& what) {
  try {
    std::size_t used = 0;
    const double v = std::stod(word, &used);
    if (used != word.size()) throw std::invalid_argument("");
    return v;
  } catch (const std::exception&) {
    l.fail(what + " '" + word + "' is not a number");
  }
}

// H from LAMMPS's box: a = (lx, 0, 0), b = (xy, ly, 0), c = (xz, yz, lz).
Mat3 box_matrix(double lx, double ly, double lz, double xy, double xz, double yz) {
  Mat3 H = Mat3::Zero();
  H(0, 0) = lx;
  H(0, 1) = xy;
  H(1, 1) = ly;
  H(0, 2) = xz;
  H(1, 2) = yz;
  H(2, 2) = lz;
  return H;
}

std::size_t atom_count(const Lines& l, const std::string& word) {
  const double n = number(l, word, "the atom count");
  if (!(n >= 2 && n <= double(1 << 28)) || n != static_cast<double>(static_cast<long long>(n)))
    l.fail("the atom count " + word + " is not an integer in 2 .. 2^28");
  return static_cast<std::size_t>(n);
}

}  // namespace

ForeignPacking read_lammps_data(const std::string& path) {
  Lines l(path);
  ForeignPacking p;
  p.source = path;
  std::string line;
  l.next(line);  // the title line
  std::size_t n = 0;
  double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0}, tilt[3] = {0, 0, 0};
  bool box[3] = {false, false, false};
  std::string section;
  while (l.next(line)) {
    const auto w = words(line);
    if (w.empty()) continue;
    if (w.size() == 2 && w[1] == "atoms") n = atom_count(l, w[0]);
    else if (w.size() == 4 && w[2].size() == 3 && w[2].substr(1) == "lo" && w[3] == w[2].substr(0, 1) + "hi") {
      const int d = w[2][0] - 'x';
      if (d < 0 || d > 2) l.fail("a box line names " + w[2] + " " + w[3]);
      lo[d] = number(l, w[0], w[2]);
      hi[d] = number(l, w[1], w[3]);
      box[d] = true;
    } else if (w.size() == 6 && w[3] == "xy") {
      for (int k = 0; k < 3; ++k) tilt[k] = number(l, w[static_cast<std::size_t>(k)], "a tilt");
    } else if (std::isalpha(static_cast<unsigned char>(w[0][0]))) {
      section = w[0];
      break;
    }
  }
  if (n == 0) l.fail("no \"N atoms\" line before the first section");
  for (int d = 0; d < 3; ++d)
    if (!box[d]) l.fail(std::string("no \"") + char('x' + d) + "lo " + char('x' + d) + "hi\" line");
  p.H = box_matrix(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], tilt[0], tilt[1], tilt[2]);
  const Vec3 origin(lo[0], lo[1], lo[2]);
  std::map<long long, std::size_t> index;  // atom id -> row
  p.position.resize(n);
  p.radius.resize(n);
  p.id.resize(n);
  bool atoms = false;
  while (!section.empty()) {
    const std::string this_section = section;
    section.clear();
    const bool is_atoms = this_section == "Atoms", is_velocities = this_section == "Velocities";
    if (is_atoms) {
      if (line.find("sphere") == std::string::npos && line.find('#') != std::string::npos)
        l.fail("the Atoms section is not atom_style sphere (\"" + line + "\"): granstiff reads id type diameter density x y z");
      atoms = true;
    }
    if (is_velocities && !atoms) l.fail("Velocities before Atoms");
    if (is_velocities) p.velocity.assign(n, Vec3::Zero()), p.angular_velocity.assign(n, Vec3::Zero());
    std::size_t rows = 0;
    while (l.next(line)) {
      const auto w = words(line);
      if (w.empty()) continue;
      if (std::isalpha(static_cast<unsigned char>(w[0][0]))) {
        section = w[0];
        break;
      }
      if (is_atoms) {
        if (w.size() != 7 && w.size() != 10) l.fail("an Atoms row of atom_style sphere has 7 or 10 columns (id type diameter density x y z [ix iy iz]), this one " + std::to_string(w.size()));
        if (rows >= n) l.fail("more Atoms rows than the " + std::to_string(n) + " atoms declared");
        const auto id = static_cast<long long>(number(l, w[0], "the atom id"));
        if (!index.emplace(id, rows).second) l.fail("atom id " + w[0] + " listed twice");
        p.id[rows] = id;
        p.radius[rows] = 0.5 * number(l, w[2], "the diameter");
        Vec3 x(number(l, w[4], "x"), number(l, w[5], "y"), number(l, w[6], "z"));
        if (w.size() == 10)
          x += p.H * Vec3(number(l, w[7], "ix"), number(l, w[8], "iy"), number(l, w[9], "iz"));
        p.position[rows] = x - origin;
        ++rows;
      } else if (is_velocities) {
        if (w.size() != 7) l.fail("a Velocities row of atom_style sphere has 7 columns (id vx vy vz wx wy wz)");
        const auto it = index.find(static_cast<long long>(number(l, w[0], "the atom id")));
        if (it == index.end()) l.fail("atom id " + w[0] + " is not in Atoms");
        p.velocity[it->second] = Vec3(number(l, w[1], "vx"), number(l, w[2], "vy"), number(l, w[3], "vz"));
        p.angular_velocity[it->second] = Vec3(number(l, w[4], "wx"), number(l, w[5], "wy"), number(l, w[6], "wz"));
      }
    }
    if (is_atoms && rows != n) l.fail("the Atoms section has " + std::to_string(rows) + " rows, the header declares " + std::to_string(n) + " atoms");
  }
  if (!atoms) l.fail("no Atoms section");
  return p;
}

ForeignPacking read_lammps_dump(const std::string& path) {
  Lines l(path);
  ForeignPacking p;
  p.source = path;
  std::string line;
  bool frame = false;
  while (l.next(line)) {
    if (line.rfind("ITEM: NUMBER OF ATOMS", 0) == 0) {
      if (!l.next(line)) l.fail("the file ends after ITEM: NUMBER OF ATOMS");
      const auto w = words(line);
      if (w.size() != 1) l.fail("expected the atom count");
      const std::size_t n = atom_count(l, w[0]);
      if (!l.next(line) || line.rfind("ITEM: BOX BOUNDS", 0) != 0) l.fail("expected ITEM: BOX BOUNDS");
      const auto flags = words(line.substr(16));
      const bool triclinic = !flags.empty() && flags[0] == "xy";
      if (std::count(flags.begin(), flags.end(), "pp") != 3) l.fail("the box is not periodic in x, y and z (" + line + ")");
      double b[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
      for (int d = 0; d < 3; ++d) {
        if (!l.next(line)) l.fail("the box bounds end early");
        const auto bw = words(line);
        if (bw.size() != (triclinic ? 3u : 2u)) l.fail("a box bounds line has " + std::to_string(bw.size()) + " numbers");
        for (std::size_t k = 0; k < bw.size(); ++k) b[d][k] = number(l, bw[k], "a box bound");
      }
      const double xy = b[0][2], xz = b[1][2], yz = b[2][2];
      // A triclinic dump gives the bounding box of the tilted cell.
      const double xlo = b[0][0] - std::min({0.0, xy, xz, xy + xz}), xhi = b[0][1] - std::max({0.0, xy, xz, xy + xz});
      const double ylo = b[1][0] - std::min(0.0, yz), yhi = b[1][1] - std::max(0.0, yz);
      p.H = box_matrix(xhi - xlo, yhi - ylo, b[2][1] - b[2][0], xy, xz, yz);
      const Vec3 origin(xlo, ylo, b[2][0]);
      if (!l.next(line) || line.rfind("ITEM: ATOMS", 0) != 0) l.fail("expected ITEM: ATOMS");
      const auto cols = words(line.substr(11));
      std::map<std::string, std::size_t> at;
      for (std::size_t k = 0; k < cols.size(); ++k) at[cols[k]] = k;
      const auto col = [&](std::initializer_list<const char*> names) -> long {
        for (const char* nm : names)
          if (at.count(nm)) return static_cast<long>(at[nm]);
        return -1;
      };
      const long cx = col({"x", "xu"}), cy = col({"y", "yu"}), cz = col({"z", "zu"});
      const long sx = col({"xs", "xsu"}), sy = col({"ys", "ysu"}), sz = col({"zs", "zsu"});
      const long cr = col({"radius"}), cd = col({"diameter"}), cid = col({"id"});
      const long ix = col({"ix"}), iy = col({"iy"}), iz = col({"iz"});
      const long cvx = col({"vx"}), cvy = col({"vy"}), cvz = col({"vz"});
      const long cwx = col({"omegax"}), cwy = col({"omegay"}), cwz = col({"omegaz"});
      const bool scaled = cx < 0 && sx >= 0;
      if ((cx < 0 || cy < 0 || cz < 0) && (sx < 0 || sy < 0 || sz < 0))
        l.fail("the ATOMS columns hold no positions (x y z, xu yu zu or xs ys zs): " + line);
      if (cr < 0 && cd < 0) l.fail("the ATOMS columns hold no radius or diameter: " + line);
      p.position.assign(n, Vec3::Zero());
      p.radius.assign(n, 0);
      p.id.assign(n, 0);
      const bool velocities = cvx >= 0 && cvy >= 0 && cvz >= 0;
      p.velocity.assign(velocities ? n : 0, Vec3::Zero());
      const bool spins = cwx >= 0 && cwy >= 0 && cwz >= 0;
      p.angular_velocity.assign(spins ? n : 0, Vec3::Zero());
      for (std::size_t a = 0; a < n; ++a) {
        if (!l.next(line)) l.fail("the frame ends after " + std::to_string(a) + " of " + std::to_string(n) + " atoms");
        const auto w = words(line);
        if (w.size() != cols.size()) l.fail("an atom row has " + std::to_string(w.size()) + " values, ITEM: ATOMS names " + std::to_string(cols.size()));
        const auto v = [&](long c, const char* what) { return number(l, w[static_cast<std::size_t>(c)], what); };
        Vec3 x = scaled ? Vec3(p.H * Vec3(v(sx, "xs"), v(sy, "ys"), v(sz, "zs")))
                        : Vec3(Vec3(v(cx, "x"), v(cy, "y"), v(cz, "z")) - origin);
        if (ix >= 0 && iy >= 0 && iz >= 0 && (cols[static_cast<std::size_t>(cx < 0 ? sx : cx)].back() != 'u'))
          x += p.H * Vec3(v(ix, "ix"), v(iy, "iy"), v(iz, "iz"));
        p.position[a] = x;
        p.radius[a] = cr >= 0 ? v(cr, "radius") : 0.5 * v(cd, "diameter");
        p.id[a] = cid >= 0 ? static_cast<std::int64_t>(v(cid, "id")) : static_cast<std::int64_t>(a + 1);
        if (velocities) p.velocity[a] = Vec3(v(cvx, "vx"), v(cvy, "vy"), v(cvz, "vz"));
        if (spins) p.angular_velocity[a] = Vec3(v(cwx, "omegax"), v(cwy, "omegay"), v(cwz, "omegaz"));
      }
      frame = true;  // and go on: the last frame in the file is the one read
    }
  }
  if (!frame) l.fail("no ITEM: NUMBER OF ATOMS: not a LAMMPS dump");
  return p;
}

long long lammps_dump_timestep(const std::string& path) {
  Lines l(path);
  std::string line;
  long long step = -1;
  while (l.next(line))
    if (line.rfind("ITEM: TIMESTEP", 0) == 0) {
      if (!l.next(line)) l.fail("the file ends after ITEM: TIMESTEP");
      step = static_cast<long long>(number(l, words(line).empty() ? "" : words(line)[0], "the timestep"));
    }
  if (step < 0) l.fail("no ITEM: TIMESTEP: not a LAMMPS dump");
  return step;
}

namespace {

// The last frame of a `dump local` whose entries have `columns` values each: the rows, and the line
// numbers they came from (for messages). Checks the frame's timestep against the atoms' (-1: none).
struct LocalFrame {
  std::vector<std::vector<double>> rows;
  std::vector<std::vector<std::string>> words;
};

LocalFrame read_local_dump(const std::string& path, std::size_t columns, const std::string& which_columns,
                           long long atoms_timestep) {
  Lines l(path);
  std::string line;
  long long step = -1;
  LocalFrame frame;
  bool found = false;
  while (l.next(line)) {
    if (line.rfind("ITEM: TIMESTEP", 0) == 0) {
      if (!l.next(line)) l.fail("the file ends after ITEM: TIMESTEP");
      const auto w = words(line);
      step = static_cast<long long>(number(l, w.empty() ? "" : w[0], "the timestep"));
      continue;
    }
    if (line.rfind("ITEM: NUMBER OF ENTRIES", 0) != 0) continue;
    if (!l.next(line)) l.fail("the file ends after ITEM: NUMBER OF ENTRIES");
    const auto nw = words(line);
    const double n = number(l, nw.empty() ? "" : nw[0], "the entry count");
    if (!(n >= 0 && n <= double(1 << 30))) l.fail("the entry count is not in 0 .. 2^30");
    while (l.next(line) && line.rfind("ITEM: ENTRIES", 0) != 0) {}  // BOX BOUNDS lines, if any
    if (line.rfind("ITEM: ENTRIES", 0) != 0) l.fail("expected ITEM: ENTRIES");
    if (words(line.substr(13)).size() != columns)
      l.fail("ITEM: ENTRIES names " + std::to_string(words(line.substr(13)).size()) + " columns; granstiff reads " +
             std::to_string(columns) + ": " + which_columns + " (docs/import.md)");
    frame = LocalFrame{};
    for (long k = 0; k < static_cast<long>(n); ++k) {
      if (!l.next(line)) l.fail("the frame ends after " + std::to_string(k) + " entries");
      auto w = words(line);
      if (w.size() != columns) l.fail("an entry has " + std::to_string(w.size()) + " values, expected " + std::to_string(columns));
      std::vector<double> v(columns);
      for (std::size_t c = 0; c < columns; ++c) v[c] = number(l, w[c], "entry value " + std::to_string(c + 1));
      frame.rows.push_back(std::move(v));
      frame.words.push_back(std::move(w));
    }
    found = true;
  }
  if (!found) l.fail("no ITEM: NUMBER OF ENTRIES: not a LAMMPS/LIGGGHTS local dump");
  if (atoms_timestep >= 0 && step != atoms_timestep)
    throw std::invalid_argument(path + ": the last frame is of timestep " + std::to_string(step) +
                                ", the atoms' of timestep " + std::to_string(atoms_timestep));
  return frame;
}

// The packing's rows of two atom ids.
std::pair<std::size_t, std::size_t> rows_of(const ForeignPacking& p, const std::map<long long, std::size_t>& row,
                                            const std::string& path, const std::vector<std::string>& w) {
  const auto i = row.find(std::stoll(w[0])), j = row.find(std::stoll(w[1]));
  if (i == row.end() || j == row.end())
    throw std::invalid_argument(path + ": atom id " + (i == row.end() ? w[0] : w[1]) + " is not in the packing " + p.source);
  return {i->second, j->second};
}

std::map<long long, std::size_t> rows_by_id(const ForeignPacking& p) {
  std::map<long long, std::size_t> row;
  for (std::size_t a = 0; a < p.id.size(); ++a) row[p.id[a]] = a;
  return row;
}

}  // namespace

void read_lammps_contacts(const std::string& path, ForeignPacking& p, long long atoms_timestep) {
  const LocalFrame frame = read_local_dump(path, 8, "patom1 patom2, pair/local p1 p2 p3 (the tangential force on "
                                                    "patom1) and p10 p11 p12 (x_1 - x_2)", atoms_timestep);
  const auto row = rows_by_id(p);
  const Mat3 H_inv = p.H.inverse();
  p.contacts.clear();
  for (std::size_t k = 0; k < frame.rows.size(); ++k) {
    const auto& v = frame.rows[k];
    const auto& w = frame.words[k];
    const auto [i, j] = rows_of(p, row, path, w);
    ForeignContact c;
    c.first = static_cast<std::int64_t>(i);
    c.second = static_cast<std::int64_t>(j);
    c.tangential_force = -Vec3(v[2], v[3], v[4]);  // LAMMPS gives the force on patom1: ours is on `second`
    // x_1 - x_2 is dumped with the image of atom 2 that touches: its shift in cells.
    const Vec3 cells = H_inv * (p.position[i] - Vec3(v[5], v[6], v[7]) - p.position[j]);
    for (int d = 0; d < 3; ++d) {
      if (!(std::abs(cells[d] - std::round(cells[d])) < 1e-3))
        throw std::invalid_argument(path + ": atoms " + w[0] + " and " + w[1] + ": the separation (" + w[5] + ", " +
                                    w[6] + ", " + w[7] + ") is not theirs in the atoms file (a frame of another timestep?)");
      c.shift[d] = static_cast<int>(std::round(cells[d]));
    }
    p.contacts.push_back(c);
  }
  p.has_contacts = true;
}

void read_liggghts_contacts(const std::string& path, ForeignPacking& p, long long atoms_timestep) {
  const LocalFrame frame = read_local_dump(path, 6, "compute pair/gran/local id force_tangential: id1 id2 "
                                                    "periodic-flag and the tangential force on id1", atoms_timestep);
  const auto row = rows_by_id(p);
  const Mat3 H_inv = p.H.inverse();
  p.contacts.clear();
  for (std::size_t k = 0; k < frame.rows.size(); ++k) {
    const auto& v = frame.rows[k];
    const auto [i, j] = rows_of(p, row, path, frame.words[k]);
    ForeignContact c;
    c.first = static_cast<std::int64_t>(i);
    c.second = static_cast<std::int64_t>(j);
    c.tangential_force = -Vec3(v[3], v[4], v[5]);  // on id1 (measured against LIGGGHTS's torques): ours on `second`
    // LIGGGHTS gives only a periodic flag: the nearest image (the cell holds 3 cut-offs, so it is the one).
    const Vec3 cells = H_inv * (p.position[j] - p.position[i]);
    for (int d = 0; d < 3; ++d) c.shift[d] = -static_cast<int>(std::round(cells[d]));
    p.contacts.push_back(c);
  }
  p.has_contacts = true;
}

bool is_lammps_dump(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot be opened");
  std::string first;
  std::getline(in, first);
  return first.rfind("ITEM:", 0) == 0;
}

ForeignPacking read_lammps_packing(const std::string& path) {
  return is_lammps_dump(path) ? read_lammps_dump(path) : read_lammps_data(path);
}

}  // namespace dem
