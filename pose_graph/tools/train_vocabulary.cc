// Trains the BRIEF bag-of-words vocabulary from folders of images (PNG/JPG, any size, converted
// to grey) with FAST training points, and writes the binary vocabulary file.
//   pose_graph_train_vocabulary --output brief_k10L4.bin [--branching 10] [--depth 4] [--seed 1]
//       [--fast-threshold 20] [--corners 500] [--max-iterations 25] <folder or image>...
#include "pose_graph/place_recognition/binary_vocabulary.h"
#include "pose_graph/place_recognition/fast_corners.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

namespace {

struct TrainingOptions {
  std::string output;
  std::vector<std::string> inputs;
  pose_graph::VocabularyTrainingParams vocabulary;
  int fast_threshold = 20;
  int corners = 500;
};

int usage(const char* program) {
  std::cerr << "usage: " << program
            << " --output FILE [--branching K] [--depth L] [--seed S] [--fast-threshold T]"
               " [--corners N] [--max-iterations I] <folder or image>...\n";
  return 2;
}

bool isImage(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg";
}

// Every image of the folders (sorted, not recursive) and the image files given directly.
std::vector<std::string> listImages(const std::vector<std::string>& inputs) {
  std::vector<std::string> images;
  for (const std::string& input : inputs) {
    if (std::filesystem::is_directory(input)) {
      std::vector<std::string> in_folder;
      for (const auto& entry : std::filesystem::directory_iterator(input)) {
        if (entry.is_regular_file() && isImage(entry.path())) in_folder.push_back(entry.path().string());
      }
      std::sort(in_folder.begin(), in_folder.end());
      images.insert(images.end(), in_folder.begin(), in_folder.end());
    } else if (std::filesystem::is_regular_file(input)) {
      images.push_back(input);
    } else {
      throw std::runtime_error(input + ": no such folder or image");
    }
  }
  return images;
}

}  // namespace

int main(int argc, char** argv) {
  TrainingOptions options;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::runtime_error(arg + " needs a value");
      return argv[++i];
    };
    try {
      if (arg == "--output") options.output = value();
      else if (arg == "--branching") options.vocabulary.branching = std::stoi(value());
      else if (arg == "--depth") options.vocabulary.depth = std::stoi(value());
      else if (arg == "--seed") options.vocabulary.seed = static_cast<std::uint32_t>(std::stoul(value()));
      else if (arg == "--max-iterations") options.vocabulary.max_iterations = std::stoi(value());
      else if (arg == "--fast-threshold") options.fast_threshold = std::stoi(value());
      else if (arg == "--corners") options.corners = std::stoi(value());
      else if (arg.rfind("--", 0) == 0) return usage(argv[0]);
      else options.inputs.push_back(arg);
    } catch (const std::exception& error) {
      std::cerr << "bad argument " << arg << ": " << error.what() << "\n";
      return usage(argv[0]);
    }
  }
  if (options.output.empty() || options.inputs.empty()) return usage(argv[0]);

  try {
    const auto start = std::chrono::steady_clock::now();
    const pose_graph::BriefExtractor brief;
    std::vector<std::vector<pose_graph::BriefDescriptor>> descriptions;
    size_t descriptor_count = 0;
    for (const std::string& path : listImages(options.inputs)) {
      const cv::Mat grey = cv::imread(path, cv::IMREAD_GRAYSCALE);
      if (grey.empty()) throw std::runtime_error(path + ": cannot read the image");
      const auto corners =
          pose_graph::detectStrongestFastCorners(grey, options.fast_threshold, options.corners);
      descriptions.push_back(brief.compute(grey, corners));
      descriptor_count += corners.size();
    }
    std::cout << "[train_vocabulary] " << descriptions.size() << " images, " << descriptor_count
              << " descriptors; k = " << options.vocabulary.branching
              << ", L = " << options.vocabulary.depth << "\n";
    const auto vocabulary = pose_graph::BinaryVocabulary::train(descriptions, options.vocabulary);
    vocabulary.save(options.output);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::cout << "[train_vocabulary] " << vocabulary.wordCount() << " words written to "
              << options.output << " (" << std::filesystem::file_size(options.output) / 1024
              << " KiB) in " << seconds << " s\n";
  } catch (const std::exception& error) {
    std::cerr << "[train_vocabulary] " << error.what() << "\n";
    return 1;
  }
  return 0;
}
