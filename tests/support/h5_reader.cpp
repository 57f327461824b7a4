// Independent reading of result files with the HDF5 C API (h5_reader.h).
#include "support/h5_reader.h"

#include <gtest/gtest.h>

namespace jointkin::test {
namespace {

// Variable-length UTF-8 strings (the layout's only string kind) of a dataset
// or attribute, read through `read`.
template <class Read>
std::vector<std::string> readVariableStrings(hid_t type, hid_t space, Read read,
                                             const std::string& what) {
    EXPECT_EQ(H5Tget_class(type), H5T_STRING) << what;
    EXPECT_GT(H5Tis_variable_str(type), 0) << what;
    EXPECT_EQ(H5Tget_cset(type), H5T_CSET_UTF8) << what;
    H5Id memType(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(memType.get(), H5T_VARIABLE);
    H5Tset_cset(memType.get(), H5T_CSET_UTF8);
    std::vector<char*> raw(static_cast<size_t>(H5Sget_simple_extent_npoints(space)), nullptr);
    EXPECT_GE(read(memType.get(), raw.data()), 0) << what;
    std::vector<std::string> values;
    for (char* s : raw) {
        values.emplace_back(s ? s : "");
        H5free_memory(s);
    }
    return values;
}

}  // namespace

H5Id openFile(const std::string& path) {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    H5Id file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
    if (!file.isValid()) ADD_FAILURE() << "cannot open " << path;
    return file;
}

bool hasLink(hid_t file, const std::string& path) {
    return H5Lexists(file, path.c_str(), H5P_DEFAULT) > 0;
}

std::vector<hsize_t> readShape(hid_t file, const std::string& path) {
    H5Id set(H5Dopen2(file, path.c_str(), H5P_DEFAULT), H5Dclose);
    if (!set.isValid()) {
        ADD_FAILURE() << "no dataset " << path;
        return {};
    }
    H5Id space(H5Dget_space(set.get()), H5Sclose);
    std::vector<hsize_t> dims(static_cast<size_t>(H5Sget_simple_extent_ndims(space.get())));
    H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
    return dims;
}

std::vector<double> readDoubles(hid_t file, const std::string& path) {
    H5Id set(H5Dopen2(file, path.c_str(), H5P_DEFAULT), H5Dclose);
    if (!set.isValid()) {
        ADD_FAILURE() << "no dataset " << path;
        return {};
    }
    H5Id type(H5Dget_type(set.get()), H5Tclose);
    EXPECT_EQ(H5Tget_class(type.get()), H5T_FLOAT) << path;
    EXPECT_EQ(H5Tget_size(type.get()), 8u) << path;
    H5Id space(H5Dget_space(set.get()), H5Sclose);
    std::vector<double> values(static_cast<size_t>(H5Sget_simple_extent_npoints(space.get())));
    EXPECT_GE(H5Dread(set.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()),
              0)
        << path;
    return values;
}

std::vector<unsigned char> readBytes(hid_t file, const std::string& path) {
    H5Id set(H5Dopen2(file, path.c_str(), H5P_DEFAULT), H5Dclose);
    if (!set.isValid()) {
        ADD_FAILURE() << "no dataset " << path;
        return {};
    }
    H5Id type(H5Dget_type(set.get()), H5Tclose);
    EXPECT_EQ(H5Tget_class(type.get()), H5T_INTEGER) << path;
    EXPECT_EQ(H5Tget_size(type.get()), 1u) << path;
    EXPECT_EQ(H5Tget_sign(type.get()), H5T_SGN_NONE) << path;
    H5Id space(H5Dget_space(set.get()), H5Sclose);
    std::vector<unsigned char> values(
        static_cast<size_t>(H5Sget_simple_extent_npoints(space.get())));
    EXPECT_GE(H5Dread(set.get(), H5T_NATIVE_UCHAR, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), 0)
        << path;
    return values;
}

H5Id openAttribute(hid_t file, const std::string& object, const std::string& name) {
    H5Id attr(H5Aopen_by_name(file, object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT),
              H5Aclose);
    if (!attr.isValid()) ADD_FAILURE() << "no attribute " << name << " on " << object;
    return attr;
}

std::vector<std::string> readStringsAttribute(hid_t file, const std::string& object,
                                              const std::string& name) {
    const H5Id attr = openAttribute(file, object, name);
    if (!attr.isValid()) return {};
    H5Id type(H5Aget_type(attr.get()), H5Tclose);
    H5Id space(H5Aget_space(attr.get()), H5Sclose);
    return readVariableStrings(
        type.get(), space.get(),
        [&](hid_t memType, char** data) { return H5Aread(attr.get(), memType, data); },
        object + "@" + name);
}

std::string readStringAttribute(hid_t file, const std::string& object, const std::string& name) {
    const std::vector<std::string> values = readStringsAttribute(file, object, name);
    if (values.size() != 1) {
        ADD_FAILURE() << object << "@" << name << " holds " << values.size() << " strings";
        return "";
    }
    return values.front();
}

std::string readStringDataset(hid_t file, const std::string& path) {
    H5Id set(H5Dopen2(file, path.c_str(), H5P_DEFAULT), H5Dclose);
    if (!set.isValid()) {
        ADD_FAILURE() << "no dataset " << path;
        return "";
    }
    H5Id type(H5Dget_type(set.get()), H5Tclose);
    H5Id space(H5Dget_space(set.get()), H5Sclose);
    const std::vector<std::string> values = readVariableStrings(
        type.get(), space.get(),
        [&](hid_t memType, char** data) {
            return H5Dread(set.get(), memType, H5S_ALL, H5S_ALL, H5P_DEFAULT, data);
        },
        path);
    return values.size() == 1 ? values.front() : "";
}

std::vector<double> readDoublesAttribute(hid_t file, const std::string& object,
                                         const std::string& name) {
    const H5Id attr = openAttribute(file, object, name);
    if (!attr.isValid()) return {};
    H5Id space(H5Aget_space(attr.get()), H5Sclose);
    std::vector<double> values(static_cast<size_t>(H5Sget_simple_extent_npoints(space.get())));
    EXPECT_GE(H5Aread(attr.get(), H5T_NATIVE_DOUBLE, values.data()), 0);
    return values;
}

std::vector<int> readIntsAttribute(hid_t file, const std::string& object, const std::string& name) {
    const H5Id attr = openAttribute(file, object, name);
    if (!attr.isValid()) return {};
    H5Id type(H5Aget_type(attr.get()), H5Tclose);
    EXPECT_EQ(H5Tget_class(type.get()), H5T_INTEGER) << name;
    EXPECT_EQ(H5Tget_size(type.get()), 4u) << name;
    H5Id space(H5Aget_space(attr.get()), H5Sclose);
    std::vector<int> values(static_cast<size_t>(H5Sget_simple_extent_npoints(space.get())));
    EXPECT_GE(H5Aread(attr.get(), H5T_NATIVE_INT, values.data()), 0);
    return values;
}

}  // namespace jointkin::test
